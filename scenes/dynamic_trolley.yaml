# A person pushes a trolley (a box of a class the detector does not know) across the view 0.95 m in
# front of the camera, then a second pushes a chair the other way 1.4 m away. Both stand still before
# and after: the trolley and the chair are movable objects (instances.json) that move only while
# pushed (moving/ says when). Camera: rpy.
#
# Measured (`doe sweep scenes/sweeps/dynamic.yaml`, 640x480, seeds 1/2/3): keypoints on moving pixels
# mean 8.0 %, p90 19 %, max 28 %, 0 of 450 frames at 30 % or more (mean over seeds);
# moving pixels mean 16.6 %.
# ATE RMSE in mm, seeds 1/2/3: none 223.7/261.8/166.5, semantic 215.0/2.6/215.3, geometric 229.0/1.9/1.7,
# doe 2.2/1.9/1.7, oracle 1.6/1.8/1.3.
# Regime A (the movers win the pose): ATE(none) >= 2 cm and >= 10 x ATE(oracle) on every seed.
name: dynamic_trolley
seed: 1
duration: 15
people:
  - {name: pusher, action: walk, path: [[-2.3, -1.35], [2.3, -1.35]], loop: false, once: true, begin: 2.0, speed: 0.6,
     stride: 1.0, height: 1.74, seed: 51,
     push: {name: trolley, class: trolley, shape: box, size: [0.9, 0.6, 1.0], texture: cardboard, position: [0.85, 0, 0.12]}}
  - {name: pusher_2, action: walk, path: [[2.3, -0.9], [-2.3, -0.9]], loop: false, once: true, begin: 7.0, speed: 0.5,
     stride: 0.9, height: 1.70, seed: 52,
     push: {name: chair_pushed, class: chair, shape: box, size: [0.6, 0.55, 0.9], texture: fabric, position: [0.7, 0, 0.05]}}
motion: {type: rpy, eye: [0.0, -2.3, 1.3], look_at: [0.0, 1.0, 0.8], amplitude_deg: [8, 8, 12], period: 15}
