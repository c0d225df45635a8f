# Thesis Sec. 5.2.5 (Fig. 5.13): the noisy-pixel filter. Ten frames of a still scene: the histogram of
# the per-pixel depth spread and the share above eps_std = 0.005 m; between two still states nothing
# moved, so every change-set pixel is a false positive, counted with and without the filter
# (tactex noise-test). Random arrangements of 0-8 objects, Kinect noise.
#   tactex experiment noise_filter [--small] --out out/noise_filter
title: The noisy-pixel filter (thesis Sec. 5.2.5, Fig. 5.13)
sweep:
  base:
    scene: ../scenes/tabletop.yaml
    generator: {objects_from: [procedural]}
    command: noise-test
  parameters:
    generator.num_objects: [0, 2, 4, 6, 8]
  repetitions: 4
  seed: 13
small:
  parameters:
    generator.num_objects: [4]
  repetitions: 2
table:
  from: results
  one_per: trial
  group_by: [generator.num_objects]
  metrics: [share_above_eps, change_sets.filtered.false_positive_rate, change_sets.unfiltered.false_positive_rate,
            change_sets.filtered.false_positives_per_object_pixel, change_sets.unfiltered.false_positives_per_object_pixel]
thesis:
  share_above_eps: nearly all points have a standard deviation of zero or close to it (Fig. 5.13 (e))
  change_sets.unfiltered.false_positive_rate: the filtered points would be false positives in the change sets
