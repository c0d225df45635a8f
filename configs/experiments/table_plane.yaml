# Thesis Sec. 5.2.4 (Fig. 5.12): the support plane's error against the number of objects on the
# table, ten random arrangements each (the generator). Each trial inspects the first state as the
# explorer senses it (explore.frames frames, the filter, the plane, candidates): no pushes.
#   tactex experiment table_plane [--small] --out out/table_plane
title: Table plane estimation against the number of objects (thesis Sec. 5.2.4, Fig. 5.12)
sweep:
  base:
    scene: ../scenes/tabletop.yaml
    generator: {objects_from: [procedural]}
    command: inspect
  parameters:
    generator.num_objects: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
  repetitions: 10
  seed: 1
small:
  parameters:
    generator.num_objects: [0, 4, 8]
  repetitions: 2
table:
  from: results
  one_per: trial
  group_by: [generator.num_objects]
  metrics: [table_plane.angle_error_deg, table_plane.distance_error_m, candidate_count, true_objects_unmatched]
thesis:
  table_plane.angle_error_deg: about 1.35 deg for every object count (AR markers as truth)
  table_plane.distance_error_m: about 0.02 m
