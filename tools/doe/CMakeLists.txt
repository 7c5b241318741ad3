# The sweep manifest reader and the shared flag parsers, a small internal library so that the fuzz
# targets (tests/fuzz) test the very code `doe` runs. Not installed.
add_library(doe_cli STATIC sweep_manifest.cc flags.cc)
target_include_directories(doe_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(doe_cli PUBLIC doe::core doe::sim doe::filter)
doe_set_warnings(doe_cli)

# The `doe` command-line tool: thin commands over the libraries.
add_executable(doe
  main.cc
  eval_command.cc
  filter_command.cc
  progress.cc
  render_command.cc
  track_command.cc
  run_command.cc
  report_table.cc
  run_report.cc
  score_command.cc
  svg_plot.cc
  sweep_command.cc
  sweep_slurm.cc
)
target_include_directories(doe PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(doe PRIVATE doe_cli doe::core doe::sim doe::filter doe::slam
                                  CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
target_compile_definitions(doe PRIVATE DOE_VERSION="${PROJECT_VERSION}")
doe_set_warnings(doe)
