# walking_xyz (two people walking around the desks, xyz camera motion) seen through a Kinect v1-like
# sensor: ICL-NUIM depth noise and quantisation, dropouts, CCD colour noise, plus motion blur, a rolling
# shutter and the TUM fr1 lens. The clean depth stays in depth_gt/. `doe render --sensor clean` renders
# the same scene without any of it.
name: walking_xyz_kinect
seed: 1
duration: 30
people:
  - {name: walker_1, action: walk, path: [[-1.875, -1.225], [1.875, -1.225], [1.875, 1.425], [-1.875, 1.425]],
     speed: 1.0, stride: 1.3, height: 1.78, seed: 11}
  - {name: walker_2, action: walk, path: [[-1.875, -1.225], [1.875, -1.225], [1.875, 1.425], [-1.875, 1.425]],
     speed: 1.0, start: 6.4, stride: 1.25, height: 1.66, build: 1.1, seed: 12}
motion: {type: xyz, eye: [0.0, -2.3, 1.3], look_at: [0.0, 1.0, 0.9], amplitude: [0.25, 0.15, 0.2], period: 12}
sensor:
  profile: kinect_v1          # depth kinect_v1, dropouts, colour noise
  seed: 1
  # The back wall is about 4.8 m away, beyond the default 4.5 m working range: the range is widened to
  # 6 m here so that the wall keeps (noisy) depth, as a real Kinect v1 still gives it.
  dropouts: {range: [0.5, 6.0], grazing_start_deg: 60, grazing_deg: 82, dark: 0.02, edge_jump: 0.1, edge_radius: 1}
  color: {noise: true, gain_drift: 0.05}
  motion_blur: {samples: 5, exposure: 0.02}
  rolling_shutter: {readout: 0.03, band_rows: 16}
  distortion: fr1
