# Google Benchmark programs (not part of ctest): build/bin/doe_bench_*.
add_executable(doe_bench_eval eval_benchmark.cc)
target_link_libraries(doe_bench_eval PRIVATE doe::core benchmark::benchmark)
doe_set_warnings(doe_bench_eval)

add_executable(doe_bench_render render_benchmark.cc)
target_link_libraries(doe_bench_render PRIVATE doe::sim benchmark::benchmark)
target_compile_definitions(doe_bench_render PRIVATE DOE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
doe_set_warnings(doe_bench_render)

add_executable(doe_bench_orb orb_benchmark.cc)
target_link_libraries(doe_bench_orb PRIVATE doe::filter benchmark::benchmark)
doe_set_warnings(doe_bench_orb)

add_executable(doe_bench_filter filter_benchmark.cc)
target_link_libraries(doe_bench_filter PRIVATE doe::filter doe::sim benchmark::benchmark TBB::tbb)
target_compile_definitions(doe_bench_filter PRIVATE DOE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
doe_set_warnings(doe_bench_filter)

add_executable(doe_bench_track track_benchmark.cc)
target_link_libraries(doe_bench_track PRIVATE doe::sim doe::slam benchmark::benchmark TBB::tbb)
target_compile_definitions(doe_bench_track PRIVATE DOE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
doe_set_warnings(doe_bench_track)

add_executable(doe_bench_sensor sensor_benchmark.cc)
target_link_libraries(doe_bench_sensor PRIVATE doe::sim benchmark::benchmark)
target_compile_definitions(doe_bench_sensor PRIVATE DOE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
doe_set_warnings(doe_bench_sensor)

add_executable(doe_bench_assets assets_benchmark.cc)
target_link_libraries(doe_bench_assets PRIVATE doe::sim benchmark::benchmark)
doe_set_warnings(doe_bench_assets)

add_executable(doe_bench_png png_benchmark.cc)
target_link_libraries(doe_bench_png PRIVATE doe::sim benchmark::benchmark TBB::tbb)
target_compile_definitions(doe_bench_png PRIVATE DOE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
doe_set_warnings(doe_bench_png)
