# A person walks straight at a slowly translating camera (xyz) until they fill most of the view
# (0.35 m away), then back and forth (three legs in 15 s); a second person crosses behind the desks.
#
# Measured (`doe sweep scenes/sweeps/dynamic.yaml`, 640x480, seeds 1/2/3): keypoints on moving pixels
# mean 15.5 %, p90 35 %, max 85 %, 58 of 450 frames at 30 % or more (mean over seeds);
# moving pixels mean 19.7 %.
# ATE RMSE in mm, seeds 1/2/3: none 157.3/130.8/68.8, semantic 3.5/8.1/5.8, geometric 128.0/144.2/69.2,
# doe 52.7/38.3/32.0, oracle 2.1/3.4/2.2.
# Regime A (the movers win the pose): ATE(none) >= 2 cm and >= 10 x ATE(oracle) on every seed.
name: dynamic_approach
seed: 1
duration: 15
people:
  - {name: walker, action: walk, path: [[0.1, 1.6], [0.05, -1.95]], loop: false, speed: 0.7, stride: 1.2, height: 1.78, seed: 11}
  - {name: crosser, action: walk, path: [[-2.2, 1.0], [2.2, 1.0]], loop: false, speed: 1.1, start: 1.0, height: 1.70, seed: 12}
motion: {type: xyz, eye: [0.0, -2.3, 1.3], look_at: [0.0, 1.0, 0.9], amplitude: [0.15, 0.08, 0.1], period: 15}
