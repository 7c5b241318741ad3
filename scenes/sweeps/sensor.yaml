# Sensor realism on the walking scenes: the clean render against the Kinect v1 profile (depth noise
# and quantisation, dropouts, colour noise), all five variants.
# `doe sweep scenes/sweeps/sensor.yaml -o out/sensor`
scenes:
  - ../walking_static.yaml
  - ../walking_xyz.yaml
  - ../walking_rpy.yaml
  - ../walking_halfsphere.yaml
variants: [none, semantic, geometric, doe, oracle]
seeds: [1]
overrides:
  - {name: clean, sensor: clean}
  - {name: kinect_v1, sensor: kinect_v1}
