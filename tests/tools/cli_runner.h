// Runs the built `doe` binary as a user would, capturing exit code, stdout and stderr.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace doe::testing {

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

// Runs DOE_BINARY with `args` (each passed as one argument, shell-quoted).
RunResult RunDoe(const std::vector<std::string>& args);
// The same, but sends `signal` (e.g. "INT", "KILL") after `after_seconds` if doe still runs
// (coreutils' timeout --preserve-status: the exit code is doe's own, or 128 + signal). SIGINT goes to
// doe's process group; SIGKILL to doe alone, and returns only once doe is gone.
RunResult RunDoeInterrupted(const std::vector<std::string>& args, double after_seconds, const std::string& signal);

// Runs `PREFIX DOE_BINARY args...` through sh: PREFIX is a command that runs the rest (e.g. "nice",
// or "unshare -m sh -c '...; exec \"$0\" \"$@\"'").
RunResult RunDoeUnder(const std::string& prefix, const std::vector<std::string>& args);

// The whole content of a file ("" when it cannot be read).
std::string Slurp(const std::filesystem::path& p);

// One column of a CSV file with a header line (frames.csv), by its name; empty if there is none.
std::vector<std::string> CsvColumn(const std::filesystem::path& csv, const std::string& column);

}  // namespace doe::testing
