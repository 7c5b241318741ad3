# The `doe` command-line tool: thin commands over the libraries.
add_executable(doe
  main.cc
  eval_command.cc
  filter_command.cc
  flags.cc
  progress.cc
  render_command.cc
  track_command.cc
  run_command.cc
  run_report.cc
  svg_plot.cc
  sweep_command.cc
  sweep_manifest.cc
)
target_include_directories(doe PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(doe PRIVATE doe::core doe::sim doe::filter doe::slam
                                  CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
target_compile_definitions(doe PRIVATE DOE_VERSION="${PROJECT_VERSION}")
doe_set_warnings(doe)
