name: fuzz_people
seed: 3
fps: 30
frames: 10
camera: {preset: fr3, width: 160, height: 120}
people:
  - {name: w1, action: walk, path: [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0]], speed: 1.0, stride: 1.3, height: 1.7, seed: 5}
motion: {type: xyz, eye: [0.0, -2.3, 1.3], look_at: [0.0, 1.0, 0.9], amplitude: [0.25, 0.15, 0.2], period: 12}
detector: {profile: perfect}
