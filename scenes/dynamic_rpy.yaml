# A person walks at the camera until 0.35 m away and back; a second crosses 0.8 m in front.
# Camera: rpy.
#
# Measured (`doe sweep scenes/sweeps/dynamic.yaml`, 640x480, seeds 1/2/3): keypoints on moving pixels
# mean 27.0 %, p90 65 %, max 87 %, 161 of 450 frames at 30 % or more (mean over seeds);
# moving pixels mean 29.7 %.
# ATE RMSE in mm, seeds 1/2/3: none 186.3/327.1/186.4, semantic 4.0/5.1/3.8, geometric 221.6/224.7/270.8,
# doe 47.4/54.4/196.8, oracle 3.0/3.3/3.6.
# Regime A (the movers win the pose): ATE(none) >= 2 cm and >= 10 x ATE(oracle) on every seed.
name: dynamic_rpy
seed: 1
duration: 15
people:
  - {name: walker_1, action: walk, path: [[-0.3, 1.3], [0.1, -1.95]], loop: false, speed: 0.7, stride: 1.2, height: 1.80, seed: 71}
  - {name: walker_2, action: walk, path: [[2.0, -1.5], [-2.0, -1.5]], loop: false, speed: 0.7, start: 1.5, stride: 1.1, height: 1.68, seed: 72}
motion: {type: rpy, eye: [0.0, -2.3, 1.3], look_at: [0.0, 1.0, 0.9], amplitude_deg: [10, 10, 15], period: 15}
