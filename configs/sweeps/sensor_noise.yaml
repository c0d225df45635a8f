# The box scene with and without sensor noise, a short and a long push budget:
#   tactex sweep run configs/sweeps/sensor_noise.yaml --out out/noise
base:
  scene: ../../tests/fixtures/scenes/good/one_box.yaml
parameters:
  scene.sensor.noise: [none, kinect]
  config.explore.max_pushes: [4, 16]
repetitions: 2
seed: 7
