# Thesis Sec. 5.2.6: the preferred angle theta* and the push distance factor xi1 on one box.
#   tactex experiment parameters [--small] --out out/parameters
title: Planner parameters theta* x xi1 (thesis Sec. 5.2.6)
sweep:
  base:
    scene: ../../tests/fixtures/scenes/good/one_box.yaml
  parameters:
    config.planner.theta_star_deg: [15, 30, 45, 60, 90]
    config.planner.xi1: [0.25, 0.5, 0.75, 1.0]
  repetitions: 3
  seed: 4
small:
  parameters:
    config.planner.theta_star_deg: [30, 60]
    config.planner.xi1: [0.5]
    config.explore.max_pushes: [6]
  repetitions: 1
table:
  from: results
  one_per: row
  group_by: [config.planner.theta_star_deg, config.planner.xi1]
  metrics: [tracking_error.median_rot_deg, tracking_error.median_trans_m, objects.pushes, objects.rotation_deg,
            objects.model.completeness, wall_time_s]
thesis:
  tracking_error.median_rot_deg: theta* of 30-45 deg keeps ICP accurate; larger turns mislead it
  objects.pushes: small theta* needs many rotations to model the full object
