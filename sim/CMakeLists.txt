# sim: scene description and parser, procedural world, renderers, camera motion.
# Depends on core only; sim and filter never include each other.
doe_add_library(sim
  SOURCES
    actors.cc
    camera_motion.cc
    detector.cc
    human_motion.cc
    humanoid.cc
    embree_renderer.cc
    make_renderer.cc
    yaml_reader.cc
    mesh.cc
    mesh_loader.cc
    office.cc
    procedural_meshes.cc
    procedural_textures.cc
    render_dataset.cc
    scene_parser.cc
    sensor.cc
    skinned_loader.cc
    skinning.cc
    texture.cc
    world_builder.cc
  DEPS
    doe::core
    embree TBB::tbb yaml-cpp assimp::assimp nlohmann_json::nlohmann_json
    opencv_core opencv_imgproc opencv_imgcodecs
)
if(TARGET PkgConfig::OSMESA)
  target_sources(doe_sim PRIVATE osmesa_renderer.cc)
  target_link_libraries(doe_sim PRIVATE PkgConfig::OSMESA)
  target_compile_definitions(doe_sim PUBLIC DOE_HAVE_OSMESA=1)
endif()
