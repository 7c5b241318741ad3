// Runs the built `doe` binary as a user would, capturing exit code, stdout and stderr.
#pragma once

#include <string>
#include <vector>

namespace doe::testing {

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

// Runs DOE_BINARY with `args` (each passed as one argument, shell-quoted).
RunResult RunDoe(const std::vector<std::string>& args);

}  // namespace doe::testing
