# Random arrangements of 0..10 objects on the default table (thesis Sec. 5.2.4), ten each; every
# trial draws its own objects from its seed. Add ycb to objects_from for YCB meshes (TACTEX_DATA_DIR).
#   tactex sweep run configs/sweeps/clutter.yaml --out out/clutter --jobs 2
base:
  scene: ../scenes/tabletop.yaml
  generator: {objects_from: [procedural], min_gap: 0.03}
parameters:
  generator.num_objects: [0, 2, 4, 6, 8, 10]
  config.explore.max_pushes: [4]
repetitions: 10
seed: 3
