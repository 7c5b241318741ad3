# A stand-alone project that uses the installed doe::filter, as a SLAM system would.
cmake_minimum_required(VERSION 3.25)
project(doe_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(doe REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE doe::filter)
