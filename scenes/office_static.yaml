# The built-in office, a hand-held camera held still (TUM fr3 *_static), 10 s.
name: office_static
seed: 1
duration: 10
motion: {type: static, eye: [0.0, -1.8, 1.3], look_at: [0.0, 1.0, 0.9]}
