# The dynamic set: scenes where moving people (and objects) decide the trajectory, all five variants,
# seeds 1-3 (office textures and details, camera jitter, the detector's errors), at each scene's own
# length at 640x480. `doe sweep scenes/sweeps/dynamic.yaml -o out/dynamic --workers 2` - see the
# README for the figures and the regime each scene is in.
scenes:
  - ../dynamic_approach.yaml
  - ../dynamic_companion.yaml
  - ../dynamic_sit_stand.yaml
  - ../dynamic_group.yaml
  - ../dynamic_trolley.yaml
  - ../dynamic_big_mover.yaml
  - ../dynamic_rpy.yaml
  - ../dynamic_halfsphere.yaml
  - ../dynamic_crowd.yaml
variants: [none, semantic, geometric, doe, oracle]
seeds: [1, 2, 3]
