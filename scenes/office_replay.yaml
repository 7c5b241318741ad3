# A recorded trajectory replayed in the office: the bundled example ground truth (a hand-held motion,
# tests/data/example_groundtruth.txt), re-anchored so that its first pose is the anchor camera.
# Any TUM groundtruth.txt works the same way (e.g. fr1/xyz's).
name: office_replay
seed: 1
duration: 15
motion:
  type: replay
  file: ../tests/data/example_groundtruth.txt
  eye: [0.0, -1.8, 1.3]
  look_at: [0.0, 1.0, 0.9]
