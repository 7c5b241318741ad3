# A stand-alone project that uses the installed doe::filter, as a SLAM system would.
cmake_minimum_required(VERSION 3.25)
project(doe_consumer LANGUAGES CXX)
# No CMAKE_CXX_STANDARD here: the exported targets declare C++20 (target_compile_features).
find_package(doe REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE doe::filter)
