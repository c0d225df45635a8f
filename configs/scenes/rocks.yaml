# The default terrain of the rock-sampling line (rock paper Sec. 2; notebooks_docs/rocks.md): a sand
# patch with small-scale relief, 3-8 rocks of 2-8 cm buried by at most 30 % of their height, some
# touching, and the paper's range sensor (camera 0.8 m above the sand looking down at 60 degrees,
# projector 0.3 m beside it, four 256 x 256 images). Every random choice follows `seed` (or --seed).
format: tactex-scene/2
seed: 0
terrain:
  size: [0.5, 0.5]          # m
  cell: 0.002               # m
  roughness: 0.001          # m RMS, wavelength about roughness_scale
  roughness_scale: 0.008    # m
  undulation: 0.005         # m RMS
  undulation_scale: 0.2     # m
  color: [194, 170, 120]
range_sensor:
  width: 256
  height: 256
  fov_deg: 30
  camera_position: [0.0, -0.46188, 0.8]   # m: 0.8 m up, 60 degrees down to the look-at point
  look_at: [0.0, 0.0, 0.0]
  projector_offset: 0.3     # m, along the camera's x axis
  noise: 0.0003             # m along the ray
rocks:
  generate:
    count: [3, 8]
    size: [0.02, 0.08]      # m, largest horizontal extent
    max_burial: 0.3         # share of the height
    touching: 0.25          # probability of being placed against an earlier rock
    placement_radius: 0.12  # m
    irregularity: 0.08
