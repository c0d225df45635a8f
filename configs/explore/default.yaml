# The exploration configuration: every key with its default (tactex explore --config C).
# Sections are the structs the modules use (experiments/include/tactex/experiments/explore_settings.hpp;
# the meaning of each key is in the comments there and in notebooks_docs/explore.md). Unknown keys are
# errors; keys left out keep these defaults; --seed overrides `seed`. Written by
# scripts/write-explore-config from `tactex explore --print-config`; a test checks it is up to date.
# Units: metres and seconds; angles in degrees (keys ending in _deg).

seed: 0

filter:
  noisy_pixels: {eps_std: 0.005, max_drift: 0.003, max_missing_fraction: 0.25}
  normal_radius: 3

perception:
  candidates: {max_height: 0.6, min_height: 0.01, min_points: 80, neighbour_distance: 0.015, within_support: true}
  initial_push:
    distance: 0.05
    height_fraction: 0.4
    max_parallel_deg: 45.0
    min_height: 0.01
    regions: {eps_deg: 12.0, min_points: 60, normal_radius: 4}
    tip_fraction: 0.8
    without_face: near_side
  plane: {confidence: 0.999, inlier_threshold: 0.01, iterations: 200, min_inlier_fraction: 0.1, refinements: 2,
    stride: 2}

tracking:
  change_sets:
    color_threshold: 60.0
    noise: {a: 0.0012, b: 0.0019, z0: 0.4}
    tau_min: 0.003
    tau_sigmas: 2.0
    use_color: false
  color_border: {band: 1, enabled: true, gap: 1, min_contrast: 24.0, min_samples: 8, window: 6}
  enlarge_below: 1000000
  enlarge_change_sets: true
  enlarge_states: 3
  fill_by_color: true
  fill_to_support: true
  free_space_grazing_deg: 15.0
  free_space_lateral: 0.006
  free_space_margin: 0.01
  free_space_min_points: 100
  hole_fill: {depth_tolerance: 0.01, enabled: true, max_fraction: 0.3, min_consistent: 0.95, min_measured: 0.5}
  icp:
    average_directions: true
    average_max_loop_deg: 3.0
    check_along: either
    check_inverse: true
    check_max_distance: 0.03
    check_min_points: 600
    check_plus_max_share: 0.25
    coarse_damping: 0.0001
    coarse_distances: [0.12, 0.06, 0.03, 0.015]
    coarse_max_iterations: 20
    coarse_max_points: 1000
    coarse_stride: 2
    coarse_tolerance: 0.0005
    fine_association: projective
    fine_distances: [0.008, 0.004]
    fine_max_points: 3000
    fine_window: 2
    icp: {loss_scale: 0.0, max_iterations: 20, max_normal_angle_deg: 0.0, min_correspondences: 20, relative_cost_tolerance: 0.01}
    max_inverse_displacement: 0.003
    max_inverse_rotation_deg: 0.0
    min_fitness: 0.3
    min_points: 100
    planar: coarse
    target_margin: 0.1
  initial_from_previous: false
  max_free_space: 0.1
  max_motion: 0.2
  max_push_distance: 0.05
  max_tilt_deg: 30.0
  min_component_pixels: 12
  min_moved_pixels: 150
  model: {voxel: 0.002}
  model_support_margin: 0.004
  other_motions: true
  projection: {close_radius: 1, occlusion_tolerance: 0.01, see_through_tolerance: 0.015, splat_size: 0.002}
  relocalize: true
  relocalize_max_free_space: 0.03
  relocalize_min_fitness: 0.0
  relocalize_placed_max_distance: 0.03
  relocalize_tie: 0.05
  relocalize_turn_cost: 0.1
  split_distance: 0.005
  split_min_explained: 0.7
  split_min_gain: 0.2
  split_motions: false
  split_parts: false
  support_margin: 0.008
  unmeasured_is_far: true

planner:
  astar_epsilon: 0.01
  cell: 0.01
  clearance: 0.01
  d_max: 0.1
  footprint: {alpha: 0.015, circular_axis_ratio: 0.85, circular_roundness: 0.8, grid: 0.004, min_coverage: 0.95}
  kind: astar
  max_expansions: 5000000
  nlopt_global_evaluations: 600
  nlopt_local_evaluations: 150
  obstacles: {max_height: 0.5, own_distance: 0.015, support_margin: 0.008, support_tolerance: 0.01}
  push: {descent_clearance: 0.004, end_margin: 0.015, height_fraction: 0.35, hull_simplify: 0.002, max_height: 0.05,
    max_rotation_shift: 0.05, max_slide: 0.02, min_height: 0.015, min_rotation_deg: 2.0, min_translation: 0.005,
    one_finger_when_narrow: true, quasi_static_rotation: true, rotation_shift_slack: 1.5, support: rim,
    tip_fraction: 0.8, touch_overlap: 0.003, touch_tolerance: 0.003}
  sigma_d: 0.02
  sigma_theta_deg: 10.0
  theta_star_deg: 30.0
  theta_step_deg: 10.0
  turn_response: {enabled: true, max_gain: 2.5, min_arc_deg: 3.0, min_gain: 0.5, min_samples: 1}
  w_d: 0.005
  w_theta: 0.05
  xi1: 0.5
  xi2: 0.5

explore: {frames: 5, growth_window: 3, known_overlap: 0.3, max_landings: 4, max_objects: 20, max_pushes: 16,
  max_stuck_pushes: 2, min_growth: 0.02, min_model_points: 300, stop_rotation_deg: 360.0, tried_distance: 0.03}

refine:
  edge_margin: 0
  enabled: true
  fallback_rotation_sigma_deg: 1.0
  fallback_translation_sigma: 0.002
  mask_depth_tolerance: 0.01
  max_curvature: 0.2
  min_view_points: 50
  normal_max_distance: 0.01
  normal_window: 2
  prior_sigma: 0.001
  solver: {loss: huber, loss_scale: 0.0015, max_correspondence_distance: 0.006, max_normal_angle_deg: 45.0,
    max_points_per_view: 300, min_pair_correspondences: 100, outer_iterations: 8, point_sigma: 0.0015,
    rotation_tolerance: 0.0002, solver_iterations: 15, translation_tolerance: 0.0001}
  turn_search: {candidates: 3, clash: 0.01, enabled: true, every_link: false, gate: 0.003, max_points: 1500,
    max_ratio: 0.5, min_agreement_ratio: 1.5, min_drop: 0.01, reach: 0.03, step_deg: 10.0, window: 4}
  whole_views: true
