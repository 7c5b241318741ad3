# A person loaded from a model file through assimp: the CesiumMan glTF walk cycle (CC BY 4.0), which
# is NOT in this repository: it is read from ../shared/assets beside the checkout. The glTF file is
# y-up; rotation_deg turns it into doe's person frame (z up, facing +x).
name: walking_cesium
seed: 1
duration: 10
people:
  - {name: cesium_man, model: ../../shared/assets/CesiumMan/CesiumMan.glb, action: walk,
     rotation_deg: [90, 0, 90], path: [[-1.875, -1.225], [1.875, -1.225], [1.875, 1.425], [-1.875, 1.425]],
     speed: 0.8}
  - {name: walker, action: walk, path: [[-1.875, -1.225], [1.875, -1.225], [1.875, 1.425], [-1.875, 1.425]],
     speed: 1.0, start: 6.4}
motion: {type: static, eye: [0.0, -2.3, 1.3], look_at: [0.0, 1.0, 0.9]}
