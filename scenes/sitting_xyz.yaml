# TUM fr3 sitting_xyz-like: two people seated at the desks, talking and gesturing (hands and heads
# move, torsos almost still); camera motion: xyz.
name: sitting_xyz
seed: 1
duration: 30
people:
  - {name: sitter_1, action: sit, position: [-0.62, -0.42, 0], yaw_deg: 90, gesture: 1.0, height: 1.76, seed: 21}
  - {name: sitter_2, action: sit, position: [0.64, -0.42, 0], yaw_deg: 90, gesture: 1.2, height: 1.68, seed: 22}
motion: {type: xyz, eye: [1.7, -1.7, 1.35], look_at: [-0.4, 0.2, 0.8], amplitude: [0.25, 0.15, 0.2], period: 12}
