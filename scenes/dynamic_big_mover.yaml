# A large non-person mover close to the camera: a 1.0 x 1.5 m poster panel pushed across the view
# 1.3 m in front of it at 0.45 m/s (for seconds it covers most of the view); a person walks behind
# the desks. Camera: xyz.
#
# Measured (`doe sweep scenes/sweeps/dynamic.yaml`, 640x480, seeds 1/2/3): keypoints on moving pixels
# mean 31.7 %, p90 80 %, max 88 %, 186 of 450 frames at 30 % or more (mean over seeds);
# moving pixels mean 22.2 %.
# ATE RMSE in mm, seeds 1/2/3: none 1006.7/980.4/946.5, semantic 1028.8/1002.1/984.2, geometric 958.2/973.0/978.3,
# doe 1016.0/984.4/997.6, oracle 2.4/2.7/2.5.
# Regime A (the movers win the pose): ATE(none) >= 2 cm and >= 10 x ATE(oracle) on every seed.
name: dynamic_big_mover
seed: 1
duration: 15
movers:
  - {name: panel, class: panel, shape: box, size: [1.0, 0.2, 1.5], texture: poster,
     path: [[-2.2, -1.0], [2.2, -1.0]], loop: false, speed: 0.45, face_path: true}
people:
  - {name: walker, action: walk, path: [[-1.9, 1.4], [1.9, 1.4]], loop: false, speed: 1.0, height: 1.75, seed: 61}
motion: {type: xyz, eye: [0.0, -2.3, 1.3], look_at: [0.0, 1.0, 0.9], amplitude: [0.15, 0.08, 0.1], period: 15}
