// A `doe` subcommand: its CLI11 sub-app and the function that runs it once its flags are parsed.
// run() returns the exit code; it may throw doe::InputError (exit code 2, see main.cc).
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace doe::cli {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command AddEvalCommand(CLI::App& root);
Command AddRenderCommand(CLI::App& root);
Command AddFilterCommand(CLI::App& root);
Command AddTrackCommand(CLI::App& root);
Command AddRunCommand(CLI::App& root);
Command AddSweepCommand(CLI::App& root);
Command AddScoreCommand(CLI::App& root);

}  // namespace doe::cli
