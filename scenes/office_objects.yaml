# Extra objects in the office: primitives with procedural and flat textures, a mesh loaded through
# assimp and a texture loaded through OpenCV (both from Debian's assimp-testmodels, installed by
# tools/setup.sh), and a 320x240 camera with supersampling.
name: office_objects
seed: 4
duration: 5
camera: {preset: fr3, width: 320, height: 240}
world:
  office: {desks: 2}
  objects:
    - {name: crate_1, shape: box, size: [0.5, 0.4, 0.4], position: [-0.75, -0.9, 0.0], texture: cardboard}
    - {name: crate_2, shape: box, size: [0.4, 0.4, 0.3], position: [-0.75, -0.9, 0.4], rotation_deg: [0, 0, 20],
       texture: {procedural: cardboard, seed: 9}}
    - {name: bin, class: bin, shape: cylinder, radius: 0.15, height: 0.45, position: [0.8, -1.0, 0.0],
       texture: {color: [0.15, 0.35, 0.7]}}
    - {name: wooden_box, shape: mesh, mesh: /usr/share/assimp/models/OBJ/box.obj, scale: 0.2,
       position: [0.3, -0.8, 0.2], texture: {file: /usr/share/assimp/models/OBJ/drkwood2.jpg, world_size: 0.4}}
motion: {type: xyz, eye: [0.0, -2.2, 1.5], look_at: [0.0, 0.5, 0.3], amplitude: [0.2, 0.1, 0.2], period: 5}
render: {supersample: 2}
