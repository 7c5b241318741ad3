# TUM fr3 walking_xyz-like: two people walk around the desks, passing about 1 m in front of the camera
# (where they cover a third to a half of the image) and behind the desks; camera motion: xyz.
name: walking_xyz
seed: 1
duration: 30
people:
  - {name: walker_1, action: walk, path: [[-1.875, -1.225], [1.875, -1.225], [1.875, 1.425], [-1.875, 1.425]],
     speed: 1.0, stride: 1.3, height: 1.78, seed: 11}
  - {name: walker_2, action: walk, path: [[-1.875, -1.225], [1.875, -1.225], [1.875, 1.425], [-1.875, 1.425]],
     speed: 1.0, start: 6.4, stride: 1.25, height: 1.66, build: 1.1, seed: 12}
motion: {type: xyz, eye: [0.0, -2.3, 1.3], look_at: [0.0, 1.0, 0.9], amplitude: [0.25, 0.15, 0.2], period: 12}
