# The built-in office, the camera on a half sphere of 1 m diameter looking at the desks
# (TUM fr3 *_halfsphere), 30 s, with hard shadows.
name: office_halfsphere
seed: 1
duration: 30
motion:
  type: halfsphere
  center: [0.0, -1.4, 1.3]
  radius: 0.5
  target: [0.0, 1.0, 0.9]
  azimuth_deg: 50
  elevation_deg: 30
  period: 15
render: {shadows: true}
