# TUM fr3 sitting_static-like: two people seated at the desks, talking and gesturing (hands and heads
# move, torsos almost still); camera motion: static.
name: sitting_static
seed: 1
duration: 30
people:
  - {name: sitter_1, action: sit, position: [-0.62, -0.42, 0], yaw_deg: 90, gesture: 1.0, height: 1.76, seed: 21}
  - {name: sitter_2, action: sit, position: [0.64, -0.42, 0], yaw_deg: 90, gesture: 1.2, height: 1.68, seed: 22}
motion: {type: static, eye: [1.7, -1.7, 1.35], look_at: [-0.4, 0.2, 0.8]}
