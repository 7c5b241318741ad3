include(GoogleTest)

# Where the shared read-only assets live (../shared beside the checkout); tests that need them skip
# when they are absent.
set(DOE_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Folder with shared test assets")

# doe_add_gtest(<name> SOURCES ... DEPS ...): one GoogleTest program, each TEST registered in ctest.
function(doe_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS;PROPERTIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    DOE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DOE_SHARED_DIR="${DOE_SHARED_DIR}"
    DOE_BINARY="$<TARGET_FILE:doe>")
  doe_set_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}" ${ARG_PROPERTIES})
endfunction()

doe_add_gtest(core_test
  SOURCES
    core/association_test.cc
    core/camera_test.cc
    core/dynamic_share_test.cc
    core/image_test.cc
    core/metrics_test.cc
    core/png_reader_test.cc
    core/png_writer_test.cc
    core/pose_test.cc
    core/rounding_test.cc
    core/text_test.cc
    core/trajectory_test.cc
    core/tum_dataset_test.cc
  DEPS doe::core opencv_calib3d
  LABELS unit)

# sim: one program per area, so each can be built and run on its own. The scene parser links
# doe::scene alone, without a renderer.
doe_add_gtest(sim_scene_test
  SOURCES sim/scene_parser_test.cc
  DEPS doe::scene
  LABELS unit)
doe_add_gtest(sim_motion_test
  SOURCES sim/camera_motion_test.cc sim/mesh_loader_test.cc
  DEPS doe::sim
  LABELS unit)
doe_add_gtest(sim_assets_test
  SOURCES sim/texture_test.cc sim/procedural_test.cc
  DEPS doe::sim opencv_features2d
  LABELS unit)
doe_add_gtest(sim_render_test
  SOURCES sim/renderer_test.cc sim/embree_renderer_test.cc
  DEPS doe::sim opencv_features2d
  LABELS unit)

doe_add_gtest(sim_people_test
  SOURCES sim/skinning_test.cc sim/people_ground_truth_test.cc sim/person_schedule_test.cc
  DEPS doe::sim
  LABELS unit)

if(TARGET PkgConfig::OSMESA)
  doe_add_gtest(sim_osmesa_test
    SOURCES sim/osmesa_renderer_test.cc
    DEPS doe::sim
    LABELS unit)
endif()

doe_add_gtest(sim_skinload_test
  SOURCES sim/skinned_loader_test.cc
  DEPS doe::sim
  LABELS unit)
doe_add_gtest(sim_humanoid_test
  SOURCES sim/humanoid_test.cc
  DEPS doe::sim opencv_features2d
  LABELS unit)
doe_add_gtest(sim_sensor_test
  SOURCES sim/sensor_test.cc
  DEPS doe::sim opencv_calib3d
  LABELS unit)
doe_add_gtest(sim_detector_test
  SOURCES sim/detector_test.cc
  DEPS doe::sim
  LABELS unit)

doe_add_gtest(filter_orb_test
  SOURCES filter/orb_test.cc
  DEPS doe::filter
  LABELS unit)
doe_add_gtest(filter_test
  SOURCES filter/dynamic_filter_test.cc filter/pipeline_test.cc filter/depth_motion_test.cc
  DEPS doe::filter
  LABELS unit)

doe_add_gtest(cli_test
  SOURCES tools/eval_cli_test.cc tools/render_cli_test.cc tools/render_osmesa_cli_test.cc tools/filter_cli_test.cc
          tools/track_cli_test.cc tools/run_cli_test.cc tools/sweep_cli_test.cc tools/degenerate_cli_test.cc
          tools/interrupt_cli_test.cc tools/limits_cli_test.cc tools/dynamic_scene_test.cc tools/score_cli_test.cc
          tools/cli_runner.cc
  DEPS doe::core opencv_imgproc opencv_imgcodecs
  LABELS cli)
add_dependencies(cli_test doe)
if(TARGET PkgConfig::OSMESA)
  target_compile_definitions(cli_test PRIVATE DOE_HAVE_OSMESA=1)
endif()

# Property tests (RapidCheck): claims of the README checked on generated inputs, shrunk on failure;
# counterexamples under build/property-failures/. DOE_PROPERTY_RUNS=N in the environment for long runs.
add_executable(property_test property/property_main.cc property/eval_properties.cc property/render_properties.cc
  property/dataset_properties.cc)
add_dependencies(property_test doe)  # the filter property runs `doe filter`
target_link_libraries(property_test PRIVATE doe::core doe::sim rapidcheck GTest::gtest TBB::tbb opencv_imgproc
  opencv_imgcodecs nlohmann_json::nlohmann_json)
if(TARGET PkgConfig::OSMESA)
  target_compile_definitions(property_test PRIVATE DOE_HAVE_OSMESA=1)
endif()
target_compile_definitions(property_test PRIVATE
  DOE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DOE_BINARY="$<TARGET_FILE:doe>"
  DOE_PROPERTY_FAILURES="${CMAKE_BINARY_DIR}/property-failures")
doe_set_warnings(property_test)
gtest_discover_tests(property_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS property TIMEOUT 600)

# `doe sweep --engine slurm` on a one-node Slurm cluster (tools/slurm_local.sh) that ctest starts before
# the slurm tests and stops after them, also when one fails (a fixture). Where Slurm is not installed
# (or not as root) slurm_up is skipped and so are the tests, saying why.
set(DOE_SLURM_DIR "${CMAKE_BINARY_DIR}/slurm")
add_test(NAME slurm_up COMMAND bash ${PROJECT_SOURCE_DIR}/tools/slurm_local.sh up ${DOE_SLURM_DIR})
set_tests_properties(slurm_up PROPERTIES FIXTURES_SETUP slurm LABELS slurm SKIP_RETURN_CODE 3 TIMEOUT 60)
add_test(NAME slurm_down COMMAND bash ${PROJECT_SOURCE_DIR}/tools/slurm_local.sh down ${DOE_SLURM_DIR})
set_tests_properties(slurm_down PROPERTIES FIXTURES_CLEANUP slurm LABELS slurm TIMEOUT 60)
doe_add_gtest(slurm_cli_test
  SOURCES tools/slurm_cli_test.cc tools/cli_runner.cc
  DEPS doe::core
  LABELS slurm
  PROPERTIES FIXTURES_REQUIRED slurm RESOURCE_LOCK slurm ENVIRONMENT "SLURM_CONF=${DOE_SLURM_DIR}/slurm.conf" TIMEOUT 300)
add_dependencies(slurm_cli_test doe)

# doe eval against an independent numpy implementation of the TUM tools' definitions
# (tests/reference). Debian's python3 is where tools/setup.sh installs numpy.
find_program(DOE_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT DOE_DEBIAN_PYTHON)
  find_program(DOE_DEBIAN_PYTHON python3)
endif()
if(DOE_DEBIAN_PYTHON)
  add_test(NAME tum_reference_agreement
           COMMAND ${DOE_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reference/check_tum_agreement.py
                   $<TARGET_FILE:doe> --cases 36 --shared ${DOE_SHARED_DIR})
  set_tests_properties(tum_reference_agreement PROPERTIES SKIP_RETURN_CODE 77 LABELS "reference" TIMEOUT 300)
  # evo itself, installed from PyPI into build/interop (skipped when no registry is reachable).
  add_test(NAME evo_interop
           COMMAND ${DOE_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/interop/evo_agreement.py $<TARGET_FILE:doe>
                   --scenes ${PROJECT_SOURCE_DIR}/scenes --work ${CMAKE_BINARY_DIR}/interop)
  set_tests_properties(evo_interop PROPERTIES SKIP_RETURN_CODE 77 LABELS "interop" TIMEOUT 900)
else()
  message(WARNING "python3 not found: the TUM reference agreement and evo interop tests are not registered")
endif()

if(DOE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# The filter library installs and works on its own (find_package(doe), doe::filter).
add_test(NAME install_consumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
                 "${DOE_SANITIZE}")
set_tests_properties(install_consumer PROPERTIES LABELS "install" TIMEOUT 300)

doe_add_gtest(slam_test
  SOURCES slam/tracker_test.cc slam/variant_result_test.cc
  DEPS doe::slam
  LABELS unit)

# The fuzz targets' inputs replayed (tests/fuzz); under DOE_BUILD_FUZZERS the top level builds them as fuzzers.
if(NOT DOE_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# The full-length validation runs: `ctest -L long` (not in tools/run_tests.sh's default run).
doe_add_gtest(long_validation_test
  SOURCES tools/long_validation_test.cc tools/cli_runner.cc
  DEPS doe::core
  LABELS long)
add_dependencies(long_validation_test doe)
