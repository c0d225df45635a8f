# Thesis Sec. 5.2.1: model accuracy per object, as tracked and with the multi-view refinement.
#   tactex experiment model_quality [--small] --out out/model_quality
title: Object model quality, sequential vs refined (thesis Sec. 5.2.1)
sweep:
  base:
    scene: ../scenes/tabletop.yaml
  parameters:
    config.refine.enabled: [false, true]
  repetitions: 3
  seed: 2
small:
  parameters:
    config.refine.enabled: [false, true]
    config.explore.max_pushes: [4]
  repetitions: 1
table:
  from: results
  one_per: row
  group_by: [objects.true_id, config.refine.enabled]
  metrics: [objects.model.chamfer_mean_m, objects.model.completeness, objects.pose_error.sequential.rot_deg,
            objects.pose_error.refined.rot_deg]
thesis:
  objects.model.chamfer_mean_m: not measured (Fig. 5.5 shows models; symmetric objects' handles are matched wrongly)
