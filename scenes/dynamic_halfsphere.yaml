# A person walks at the camera until about 0.45 m from the sphere's centre and back while a
# second crosses 0.75 m in front of it; the camera moves on a half sphere.
#
# Measured (`doe sweep scenes/sweeps/dynamic.yaml`, 640x480, seeds 1/2/3): keypoints on moving pixels
# mean 22.8 %, p90 45 %, max 96 %, 115 of 450 frames at 30 % or more (mean over seeds);
# moving pixels mean 27.2 %.
# ATE RMSE in mm, seeds 1/2/3: none 79.3/69.6/119.3, semantic 13.8/5.1/4.3, geometric 27.4/11.0/93.5,
# doe 3.6/4.1/3.6, oracle 3.0/3.1/2.7.
# Regime A (the movers win the pose): ATE(none) >= 2 cm and >= 10 x ATE(oracle) on every seed.
name: dynamic_halfsphere
seed: 1
duration: 15
people:
  - {name: walker_1, action: walk, path: [[-1.8, -1.15], [1.8, -1.15]], loop: false, speed: 0.6, stride: 1.0, height: 1.78, seed: 81}
  - {name: walker_2, action: walk, path: [[0.2, 1.4], [0.0, -1.45]], loop: false, speed: 0.7, stride: 1.1, height: 1.70, seed: 82}
motion: {type: halfsphere, center: [0.0, -1.9, 1.3], radius: 0.4, target: [0.0, 1.0, 0.9], azimuth_deg: 45, elevation_deg: 25, period: 15}
