# A* against NLopt on the default scene: push errors, planning time, how objects ended.
#   tactex experiment planners [--small] --out out/planners
title: Push planners, A* vs NLopt
sweep:
  base:
    scene: ../scenes/tabletop.yaml
  parameters:
    config.planner.kind: [astar, nlopt]
  repetitions: 3
  seed: 5
small:
  parameters:
    config.planner.kind: [astar, nlopt]
    config.explore.max_pushes: [4]
  repetitions: 1
table:
  from: results
  one_per: trial
  group_by: [config.planner.kind]
  metrics: [push_error.translate_median_m, push_error.rotate_median_deg, time_split.planning_s, wall_time_s]
thesis:
  push_error.translate_median_m: the thesis plans with a potential field over a grid (A*-like); NLopt is ours
