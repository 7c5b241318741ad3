# The default suite's dynamic scene (tests/tools/dynamic_scene_test.cc): 2 s at 320x240 in which a
# person walks at a hand-held camera from 0.9 m to 0.4 m while another crosses behind, so that moving
# pixels and the keypoints on them make up 30 % or more of most frames (measured: pixels in 57 of 60
# frames, keypoints in 38 of 60).
name: dynamic_short
seed: 1
frames: 60
camera: {width: 320, height: 240}
people:
  - {name: walker, action: walk, path: [[0.05, -1.4], [0.0, -1.9]], loop: false, once: true, speed: 0.3, stride: 0.7, height: 1.78, seed: 11}
  - {name: crosser, action: walk, path: [[-1.3, -0.7], [1.3, -0.7]], loop: false, speed: 1.0, start: 0.8, height: 1.70, seed: 12}
motion: {type: static, eye: [0.0, -2.3, 1.3], look_at: [0.0, 1.0, 0.9]}
