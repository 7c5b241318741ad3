// doe: dynamic-object elimination for RGB-D SLAM, made measurable.
// Exit codes: 0 success, 2 bad input (a file, a flag, a value), 1 an internal error.
#include <cstdio>
#include <exception>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/error.h"
#include "tools/doe/command.h"

int main(int argc, char** argv) {
  CLI::App app{
      "doe - dynamic-object elimination for RGB-D SLAM, made measurable.\n"
      "Exit codes: 0 success, 2 bad input (file, flag or value), 1 internal error.",
      "doe"};
  app.set_version_flag("--version", DOE_VERSION);
  app.require_subcommand(1);
  app.fallthrough(false);

  std::vector<doe::cli::Command> commands = {
      doe::cli::AddEvalCommand(app),
      doe::cli::AddRenderCommand(app),
      doe::cli::AddFilterCommand(app),
      doe::cli::AddTrackCommand(app),
      doe::cli::AddRunCommand(app),
      doe::cli::AddSweepCommand(app),
      doe::cli::AddScoreCommand(app),
  };

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help, version or the error
    return code == 0 ? 0 : 2;
  }

  try {
    for (const auto& command : commands) {
      if (command.app->parsed()) return command.run();
    }
  } catch (const doe::InputError& e) {
    std::fprintf(stderr, "doe: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "doe: internal error: %s\n", e.what());
    return 1;
  }
  return 1;
}
