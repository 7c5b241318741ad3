# A harder walking scene than TUM's: four people walk back and forth across the view 0.9-1.6 m in
# front of a slowly translating camera (xyz motion), so that for long stretches they carry a large
# share of the keypoints - the regime where feature-based tracking without a dynamic filter breaks.
name: walking_crowd
seed: 1
duration: 30
people:
  - {name: walker_1, action: walk, path: [[-1.9, -1.35], [1.9, -1.35]], loop: false,
     speed: 0.9, stride: 1.25, height: 1.78, seed: 11}
  - {name: walker_2, action: walk, path: [[1.9, -1.05], [-1.9, -1.05]], loop: false,
     speed: 0.8, start: 1.5, stride: 1.2, height: 1.66, build: 1.1, seed: 12}
  - {name: walker_3, action: walk, path: [[-1.9, -0.75], [1.9, -0.75]], loop: false,
     speed: 1.1, start: 3.0, stride: 1.35, height: 1.72, seed: 13}
  - {name: walker_4, action: walk, path: [[1.9, -1.5], [-1.9, -1.5]], loop: false,
     speed: 0.7, start: 0.8, stride: 1.1, height: 1.60, build: 0.95, seed: 14}
motion: {type: xyz, eye: [0.0, -2.3, 1.3], look_at: [0.0, 1.0, 0.9], amplitude: [0.25, 0.15, 0.2], period: 12}
