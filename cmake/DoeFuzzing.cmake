# DOE_BUILD_FUZZERS: the libFuzzer targets of tests/fuzz (one per reader of outside input), built
# with clang as -fsanitize=fuzzer,address,undefined; everything they link is compiled with
# -fsanitize=fuzzer-no-link,address,undefined so coverage reaches doe's own readers. Use the `fuzz`
# preset (CMakePresets.json) and tools/fuzz.sh. Without the option the same sources build into replay
# programs that ctest runs over the seeds and regressions (tests/fuzz/CMakeLists.txt).
option(DOE_BUILD_FUZZERS "Build the libFuzzer targets (clang only; see tools/fuzz.sh)" OFF)

if(DOE_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "DOE_BUILD_FUZZERS needs clang (libFuzzer), but the C++ compiler is "
                        "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER}. Configure with "
                        "-DCMAKE_CXX_COMPILER=clang++ (Debian: clang-14, libclang-rt-14-dev), or use "
                        "`cmake --preset fuzz`.")
  endif()
  # UB aborts (like a crash) so libFuzzer keeps the input.
  set(DOE_SANITIZE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_compile_options(-fsanitize=fuzzer-no-link ${DOE_SANITIZE_FLAGS} -g)
  add_link_options(${DOE_SANITIZE_FLAGS})
endif()
