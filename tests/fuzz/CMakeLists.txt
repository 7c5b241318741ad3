# One fuzz target per reader of outside input: tests/fuzz/<target>_fuzzer.cc defines
# LLVMFuzzerTestOneInput. With DOE_BUILD_FUZZERS (clang) each becomes a libFuzzer program
# bin/<target>_fuzzer (run them with tools/fuzz.sh); otherwise each becomes a replay program
# bin/<target>_fuzz_replay that ctest runs over seeds/<target>/, regressions/<target>/ and the repository
# files given below, so every input a fuzzer once crashed on stays a test.

# doe_add_fuzz_target(<target> DEPS ... [REPLAY_INPUTS ...])
function(doe_add_fuzz_target target)
  cmake_parse_arguments(ARG "" "" "DEPS;REPLAY_INPUTS" ${ARGN})
  if(DOE_BUILD_FUZZERS)
    set(program ${target}_fuzzer)
    add_executable(${program} ${target}_fuzzer.cc)
    target_link_options(${program} PRIVATE -fsanitize=fuzzer)
    add_dependencies(doe_fuzzers ${program})
  else()
    set(program ${target}_fuzz_replay)
    add_executable(${program} ${target}_fuzzer.cc replay_main.cc)
    set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${target})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
    endif()
    add_test(NAME fuzz_replay_${target} COMMAND ${program} ${inputs} ${ARG_REPLAY_INPUTS})
    set_tests_properties(fuzz_replay_${target} PROPERTIES LABELS unit TIMEOUT 120)
  endif()
  target_link_libraries(${program} PRIVATE ${ARG_DEPS})
  target_include_directories(${program} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${program} PRIVATE DOE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  doe_set_warnings(${program})
endfunction()

if(DOE_BUILD_FUZZERS)
  add_custom_target(doe_fuzzers)
endif()

set(data ${PROJECT_SOURCE_DIR}/tests/data)
doe_add_fuzz_target(trajectory DEPS doe::core
  REPLAY_INPUTS ${data}/example_groundtruth.txt ${data}/example_estimate.txt)
doe_add_fuzz_target(tum_list DEPS doe::core)
doe_add_fuzz_target(png DEPS doe::core)
doe_add_fuzz_target(camera_yaml DEPS doe::core)
doe_add_fuzz_target(detections DEPS doe::core)
doe_add_fuzz_target(boxes DEPS doe::sim)
doe_add_fuzz_target(instances DEPS doe::filter)
doe_add_fuzz_target(scene DEPS doe::scene REPLAY_INPUTS ${PROJECT_SOURCE_DIR}/scenes)
doe_add_fuzz_target(sweep_manifest DEPS doe_cli REPLAY_INPUTS ${PROJECT_SOURCE_DIR}/scenes/sweeps)
