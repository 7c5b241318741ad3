# A group crosses close in front of a hand-held camera (static): three people 0.55, 0.9 and 1.25 m
# away, two walking one way and one the other, back and forth.
#
# Measured (`doe sweep scenes/sweeps/dynamic.yaml`, 640x480, seeds 1/2/3): keypoints on moving pixels
# mean 11.6 %, p90 43 %, max 73 %, 73 of 450 frames at 30 % or more (mean over seeds);
# moving pixels mean 17.0 %.
# ATE RMSE in mm, seeds 1/2/3: none 81.8/117.9/125.5, semantic 6.8/2.4/5.5, geometric 7.2/191.8/7.2,
# doe 6.1/6.2/4.6, oracle 2.1/1.7/1.8.
# Regime A (the movers win the pose): ATE(none) >= 2 cm and >= 10 x ATE(oracle) on every seed.
name: dynamic_group
seed: 1
duration: 15
people:
  - {name: group_1, action: walk, path: [[-2.4, -1.75], [2.4, -1.75]], loop: false, speed: 0.6, stride: 1.1, height: 1.80, seed: 41}
  - {name: group_2, action: walk, path: [[-2.4, -1.4], [2.4, -1.4]], loop: false, speed: 0.6, start: 0.6, stride: 1.1, height: 1.65, build: 1.2, seed: 42}
  - {name: group_3, action: walk, path: [[2.4, -1.05], [-2.4, -1.05]], loop: false, speed: 0.6, start: 0.3, stride: 1.1, height: 1.72, seed: 43}
motion: {type: static, eye: [0.0, -2.3, 1.3], look_at: [0.0, 1.0, 0.9]}
