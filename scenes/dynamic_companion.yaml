# The camera moves sideways along the room (waypoints, about 0.38 m/s) while a person walks beside
# it at about the same speed 0.55 m in front: their body stays nearly still in the image while the
# background streams past, the motion that can win the pose. A second person crosses behind the desks.
#
# Measured (`doe sweep scenes/sweeps/dynamic.yaml`, 640x480, seeds 1/2/3): keypoints on moving pixels
# mean 23.8 %, p90 43 %, max 55 %, 139 of 360 frames at 30 % or more (mean over seeds);
# moving pixels mean 32.7 %.
# ATE RMSE in mm, seeds 1/2/3: none 905.3/470.2/311.5, semantic 15.3/10.0/59.0, geometric 418.8/725.3/421.4,
# doe 6.1/5.8/4.6, oracle 9.0/7.4/10.9.
# Regime A (the movers win the pose): ATE(none) >= 2 cm and >= 10 x ATE(oracle) on every seed.
name: dynamic_companion
seed: 1
duration: 12
people:
  - {name: companion, action: walk, path: [[-1.9, -1.7], [1.9, -1.7]], loop: false, once: true, begin: 1.0,
     speed: 0.45, stride: 0.9, height: 1.78, build: 1.25, seed: 31}
  - {name: passer, action: walk, path: [[2.0, 0.9], [-2.0, 0.9]], loop: false, speed: 0.9, height: 1.66, seed: 32}
motion:
  type: waypoints
  waypoints:
    - {time: 0, eye: [-1.6, -2.25, 1.35], look_at: [-1.4, 1.0, 0.9]}
    - {time: 1.5, eye: [-1.5, -2.25, 1.35], look_at: [-1.3, 1.0, 0.9]}
    - {time: 10, eye: [1.7, -2.25, 1.35], look_at: [1.5, 1.0, 0.9]}
    - {time: 12, eye: [1.8, -2.25, 1.35], look_at: [1.6, 1.0, 0.9]}
