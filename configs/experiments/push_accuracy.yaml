# Thesis Sec. 5.2.3 (Fig. 5.10): planned against executed pushes, per action type, with the unwanted
# component (a translation's turn, a rotation's shift). Oracle models (tactex push-test): the
# planner and the physics alone, not perception's models.
#   tactex experiment push_accuracy [--small] --out out/push_accuracy
title: Accuracy of the manipulations (thesis Sec. 5.2.3, Fig. 5.10)
sweep:
  base:
    scene: ../scenes/tabletop.yaml
    command: push-test
    pushes: 20
  parameters:
    config.planner.kind: [astar]
  repetitions: 1
  seed: 6
small:
  base:
    scene: ../scenes/tabletop.yaml
    command: push-test
    pushes: 2
table:
  from: steps
  one_per: row
  group_by: [step.type]
  metrics: [step.error, step.unwanted]
thesis:
  step.error: rotations about 5.5 deg (std 4.5 deg); translations about 0.02 m
  step.unwanted: rotations shift the object about 0.05 m; translations turn it about 11 deg
