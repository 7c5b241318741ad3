# A walk-through on waypoints (a C1 spline), 12 s, in a larger office with three desks.
name: office_waypoints
seed: 2
duration: 12
world:
  office: {width: 7.5, depth: 6, desks: 3}
motion:
  type: waypoints
  waypoints:
    - {time: 0, eye: [-2.0, -2.2, 1.4], look_at: [0.0, 1.0, 0.9]}
    - {time: 4, eye: [0.0, -2.0, 1.5], look_at: [0.5, 1.5, 0.9]}
    - {time: 8, eye: [2.0, -1.8, 1.3], look_at: [-0.5, 1.0, 1.0]}
    - {time: 12, eye: [2.4, 0.0, 1.4], look_at: [-1.0, 1.0, 0.9]}
