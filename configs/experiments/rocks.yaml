# Rock sampling (rock paper, notebooks_docs/rocks.md): the whole cycle (range image, features,
# selection, deformable contours, superquadrics, deformable surfaces, clam-shell grasps one rock after
# another in MuJoCo) over 50 seeded terrains, scored against each terrain's truth. Means (std) over the terrains; `tactex rocks --terrains 50` pools
# them instead.
#   tactex experiment rocks [--small] --out out/rocks
title: Rock perception and grasping over 50 seeded terrains (rock paper Sec. 2-6; rocks.md)
sweep:
  base:
    scene: ../scenes/rocks.yaml
    command: rocks
    model: surface
  parameters:
    scene.range_sensor.noise: [0.0003]
  repetitions: 50
  seed: 0
small:
  repetitions: 2
table:
  from: results
  one_per: row
  group_by: [scene.range_sensor.noise]
  metrics: [detection.recall, detection.precision, contour_iou_median, fit.size_error_median, fit.center_error_median_m,
            surface_distance_median_m, grasp.success_rate, grasp.graspable, grasp.succeeded]
