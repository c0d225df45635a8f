# The planner's theta* x xi1 grid on the default scene (thesis Sec. 5.2.6), three repetitions:
#   tactex sweep run configs/sweeps/theta_xi.yaml --out out/theta_xi --jobs 2
#   tactex sweep merge out/theta_xi
base:
  scene: ../scenes/tabletop.yaml
  config: ../explore/default.yaml
  command: explore
parameters:
  config.planner.theta_star_deg: [15, 30, 45, 60, 90]
  config.planner.xi1: [0.25, 0.5, 0.75, 1.0]
mode: grid
repetitions: 3
seed: 1
