# sim: the simulator. Depends on core only; sim and filter never include each other.
#
# Its folders, bottom up; a folder includes only itself, core and the folders above it in this list:
#   scene/    doe::scene (core and yaml-cpp only, no renderer): the scene description (scene.h), its
#             parser (scene_parser.cc), the strict YAML reader (yaml_reader.h), the sensor profiles
#             (sensor_profile.cc) and SceneWarnings (scene_warnings.cc).
#   world/    what a world is made of: World (world.h), meshes and mesh files, textures, the procedural
#             office, meshes and textures.
#   render/   the Renderer interface (renderer.h), the Embree and OSMesa backends, the dynamic-geometry
#             staging they share (dynamic_geometry.h) and the backend by name (make_renderer.h).
#   people/   skinning, the procedural humanoid and its motions, skinned model files, and the actors
#             that pose people and rigid movers per frame.
#   dataset/  from a scene to a dataset: world_builder (scene -> world, actors, camera motion),
#             camera_motion, the sensor model, the simulated detector and RenderDataset (`doe render`).
# doe::sim is everything but scene/ and links doe::scene.
doe_add_library(scene
  SOURCES
    scene/scene_parser.cc
    scene/scene_warnings.cc
    scene/sensor_profile.cc
    scene/yaml_reader.cc
  DEPS
    doe::core yaml-cpp
)

doe_add_library(sim
  SOURCES
    dataset/camera_motion.cc
    dataset/detector.cc
    dataset/render_dataset.cc
    dataset/sensor.cc
    dataset/world_builder.cc
    people/actors.cc
    people/human_motion.cc
    people/humanoid.cc
    people/person_schedule.cc
    people/skinned_loader.cc
    people/skinning.cc
    render/dynamic_geometry.cc
    render/embree_renderer.cc
    render/make_renderer.cc
    world/mesh.cc
    world/mesh_loader.cc
    world/office.cc
    world/procedural_meshes.cc
    world/procedural_textures.cc
    world/texture.cc
  DEPS
    doe::core doe::scene
    embree TBB::tbb assimp::assimp nlohmann_json::nlohmann_json
    opencv_core opencv_imgproc opencv_imgcodecs
)
if(TARGET PkgConfig::OSMESA)
  target_sources(doe_sim PRIVATE render/osmesa_renderer.cc)
  target_link_libraries(doe_sim PRIVATE PkgConfig::OSMESA)
  target_compile_definitions(doe_sim PUBLIC DOE_HAVE_OSMESA=1)
endif()
