# Helpers that give every doe target the same flags and include layout.

# doe_set_warnings(<target>): warnings on for doe's own code, -Werror unless DOE_WERROR is off.
function(doe_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wold-style-cast -Wcast-align -Woverloaded-virtual
                                           -Wimplicit-fallthrough)
  # GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string concatenation at -O2
  # (GCC bug 105651); they are not in doe's code.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
  if(DOE_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# doe_add_library(<name> SOURCES ... [DEPS ...]): one library per layer, target doe_<name>,
# alias doe::<name>. Headers are included as "<layer>/<file>.h" from the source root.
function(doe_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  set(target doe_${name})
  add_library(${target} ${ARG_SOURCES})
  add_library(doe::${name} ALIAS ${target})
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                               $<INSTALL_INTERFACE:include/doe>)
  target_link_libraries(${target} PUBLIC ${ARG_DEPS})
  # Consumers of the installed package compile doe's headers as C++20 too.
  target_compile_features(${target} PUBLIC cxx_std_20)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  doe_set_warnings(${target})
endfunction()

# DOE_SANITIZE=<list>: build every target (libraries, the doe binary, tests) with
# -fsanitize=<list>, e.g. address,undefined (the `asan` preset in CMakePresets.json). UBSan findings
# abort (-fno-sanitize-recover) so a test cannot pass over one. Empty: no sanitizers.
set(DOE_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list for all doe targets (empty: none)")
if(DOE_SANITIZE)
  add_compile_options(-fsanitize=${DOE_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${DOE_SANITIZE})
  if(DOE_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
  # GCC documents that the sanitizers' instrumentation makes -Wmaybe-uninitialized report false
  # positives; GCC 12 does so inside libstdc++'s std::regex (std::function in _NFA::_M_insert_*,
  # instantiated by core/dataset_camera.cc), which -Werror would turn into a build failure.
  # Ordinary builds keep the warning.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
  # Tests that must behave differently under a sanitizer (an address-space ulimit cannot hold ASan's
  # shadow memory) see DOE_SANITIZED.
  add_compile_definitions(DOE_SANITIZED=1)
  message(STATUS "Sanitizers on: -fsanitize=${DOE_SANITIZE}")
endif()
