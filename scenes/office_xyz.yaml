# The built-in office, the camera translated along its x, y and z axes (TUM fr3 *_xyz), 30 s.
name: office_xyz
seed: 1
duration: 30
camera: {preset: fr3}
motion:
  type: xyz
  eye: [0.0, -1.8, 1.3]
  look_at: [0.0, 1.0, 0.9]
  amplitude: [0.25, 0.15, 0.25]
  period: 12
