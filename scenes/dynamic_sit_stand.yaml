# Two people sit at the desks, talking and gesturing; at 3 s and at 8 s one stands up, turns, walks
# towards the camera, passes 0.45 m in front of it and leaves along the front wall (TUM's
# sitting-to-walking: slow motion turning into fast). Camera: static (hand-held).
#
# Measured (`doe sweep scenes/sweeps/dynamic.yaml`, 640x480, seeds 1/2/3): keypoints on moving pixels
# mean 14.8 %, p90 45 %, max 93 %, 73 of 480 frames at 30 % or more (mean over seeds);
# moving pixels mean 11.9 %.
# ATE RMSE in mm, seeds 1/2/3: none 320.1/369.0/58.2, semantic 5.3/2.7/3.6, geometric 356.0/324.4/319.0,
# doe 69.1/38.4/57.7, oracle 1.6/1.6/1.7.
# Regime A (the movers win the pose): ATE(none) >= 2 cm and >= 10 x ATE(oracle) on every seed.
name: dynamic_sit_stand
seed: 1
duration: 16
people:
  - {name: sitter_1, action: sit, position: [-0.62, -0.42, 0], yaw_deg: 90, gesture: 1.0, height: 1.76, seed: 21,
     stand_up: 3, path: [[-1.1, -0.95], [-0.15, -1.25], [0.0, -1.85], [2.2, -1.95]], speed: 0.8, loop: false, once: true}
  - {name: sitter_2, action: sit, position: [0.64, -0.42, 0], yaw_deg: 90, gesture: 1.2, height: 1.68, seed: 22,
     stand_up: 8, path: [[1.1, -0.95], [0.15, -1.25], [0.0, -1.85], [-2.2, -1.95]], speed: 0.8, loop: false, once: true}
motion: {type: static, eye: [0.0, -2.3, 1.3], look_at: [0.0, 1.0, 0.8]}
