# The built-in office, the camera rotated about its axes (TUM fr3 *_rpy), 20 s.
name: office_rpy
seed: 1
duration: 20
motion: {type: rpy, eye: [0.0, -1.8, 1.3], look_at: [0.0, 1.0, 0.9], amplitude_deg: [15, 15, 20], period: 9}
