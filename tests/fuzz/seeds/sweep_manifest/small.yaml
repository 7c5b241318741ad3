scenes: [../office_static.yaml]
variants: [none, doe]
seeds: [1, 2]
frames: 3
size: 160x120
workers: 1
overrides:
  - {name: default}
  - {name: theta-0.8, theta: 0.8, detector_profile: perfect}
