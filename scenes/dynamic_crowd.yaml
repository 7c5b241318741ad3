# walking_crowd's four people walking back and forth 0.8-1.6 m in front of a translating camera (xyz),
# 15 s: their boxes cover so much of the view that removing everything in them leaves too little to
# track, while their incoherent motions never win the pose.
#
# Measured (`doe sweep scenes/sweeps/dynamic.yaml`, 640x480, seeds 1/2/3): keypoints on moving pixels
# mean 10.4 %, p90 20 %, max 29 %, 0 of 450 frames at 30 % or more (mean over seeds);
# moving pixels mean 24.1 %.
# ATE RMSE in mm, seeds 1/2/3: none 2.3/2.5/2.2, semantic 121.3/102.5/142.1, geometric 2.3/2.4/2.2,
# doe 2.9/3.0/4.0, oracle 2.3/2.4/2.1.
# Regime B (the boxes cost more than the people): ATE(semantic) >= 10 x ATE(none) and
# ATE(none) <= 1.5 x ATE(oracle) on every seed.
name: dynamic_crowd
seed: 1
duration: 15
people:
  - {name: walker_1, action: walk, path: [[-1.9, -1.35], [1.9, -1.35]], loop: false,
     speed: 0.9, stride: 1.25, height: 1.78, seed: 11}
  - {name: walker_2, action: walk, path: [[1.9, -1.05], [-1.9, -1.05]], loop: false,
     speed: 0.8, start: 1.5, stride: 1.2, height: 1.66, build: 1.1, seed: 12}
  - {name: walker_3, action: walk, path: [[-1.9, -0.75], [1.9, -0.75]], loop: false,
     speed: 1.1, start: 3.0, stride: 1.35, height: 1.72, seed: 13}
  - {name: walker_4, action: walk, path: [[1.9, -1.5], [-1.9, -1.5]], loop: false,
     speed: 0.7, start: 0.8, stride: 1.1, height: 1.60, build: 0.95, seed: 14}
motion: {type: xyz, eye: [0.0, -2.3, 1.3], look_at: [0.0, 1.0, 0.9], amplitude: [0.25, 0.15, 0.2], period: 12}
