# A non-person mover: a cardboard box pushed back and forth across the view, and a rolling bin on a
# loop. Their classes are not ones the detector knows, so only the geometric test can catch them.
name: office_mover
seed: 1
duration: 20
movers:
  - {name: pushed_box, class: box, shape: box, size: [0.5, 0.4, 0.45], texture: cardboard,
     path: [[-1.8, -1.2], [1.8, -1.2]], loop: false, speed: 0.5}
  - {name: rolling_bin, class: bin, shape: cylinder, radius: 0.2, height: 0.5, texture: {procedural: metal},
     path: [[-1.9, 1.4], [-1.9, -1.2], [1.9, -1.2], [1.9, 1.4]], speed: 0.4, start: 3}
motion: {type: static, eye: [0.0, -2.3, 1.3], look_at: [0.0, 1.0, 0.7]}
