# The eight TUM fr3-like scenes (walking and sitting people; static, xyz, rpy and halfsphere camera
# motion), all five variants, three seeds (people's paths and motions, the detector's errors), 30 s
# each at 640x480. `doe sweep scenes/sweeps/fr3.yaml -o out/fr3` - see the README for the figures.
scenes:
  - ../walking_static.yaml
  - ../walking_xyz.yaml
  - ../walking_rpy.yaml
  - ../walking_halfsphere.yaml
  - ../sitting_static.yaml
  - ../sitting_xyz.yaml
  - ../sitting_rpy.yaml
  - ../sitting_halfsphere.yaml
variants: [none, semantic, geometric, doe, oracle]
seeds: [1, 2, 3]
