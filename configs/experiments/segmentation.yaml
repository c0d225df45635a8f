# Thesis Sec. 5.2.2 (Fig. 5.8): segmentation by projection against the number of manipulations.
#   tactex experiment segmentation [--small] --out out/segmentation
title: Segmentation against the number of manipulations (thesis Sec. 5.2.2, Fig. 5.8)
sweep:
  base:
    scene: ../scenes/tabletop.yaml
  parameters:
    config.explore.max_pushes: [16]
  repetitions: 3
  seed: 3
small:
  parameters:
    config.explore.max_pushes: [4]
  repetitions: 1
table:
  from: steps
  one_per: row
  group_by: [objects.true_id, step]
  metrics: [step.segmentation.recall, step.segmentation.false_positive_rate]
thesis:
  step.segmentation.recall: 95 % of the object's pixels after six manipulations
  step.segmentation.false_positive_rate: rising with the manipulations (ICP errors accumulate)
