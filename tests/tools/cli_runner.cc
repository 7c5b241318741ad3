#include "tests/tools/cli_runner.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace doe::testing {

namespace {

std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

RunResult RunDoe(const std::vector<std::string>& args) { return RunDoeUnder("", args); }

RunResult RunDoeInterrupted(const std::vector<std::string>& args, double after_seconds, const std::string& signal) {
  if (after_seconds <= 0) return RunDoeUnder("", args);
  // SIGKILL with --foreground: to doe alone, and timeout returns once doe is reaped. Without it,
  // timeout sends SIGKILL to its process group too, itself included, and so returns while doe is
  // still being torn down (seen in /proc as running for tens of milliseconds, longer on a loaded
  // machine); a rerun started then finds the killed run's partial folder owned by a live process and
  // rightly leaves it (CI once failed on that). SIGINT goes to the whole group, as a Ctrl-C does.
  const std::string mode = signal == "KILL" ? "--foreground " : "";
  return RunDoeUnder("timeout --preserve-status " + mode + "-s " + signal + " " + std::to_string(after_seconds), args);
}

RunResult RunDoeUnder(const std::string& prefix, const std::vector<std::string>& args) {
  static int counter = 0;
  const auto base = std::filesystem::temp_directory_path() /
                    ("doe_cli_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  std::string command = prefix.empty() ? Quote(DOE_BINARY) : prefix + " " + Quote(DOE_BINARY);
  for (const auto& a : args) command += " " + Quote(a);
  command += " >" + Quote(base.string() + ".out") + " 2>" + Quote(base.string() + ".err") + " </dev/null";
  const int status = std::system(command.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = Slurp(base.string() + ".out");
  r.err = Slurp(base.string() + ".err");
  std::filesystem::remove(base.string() + ".out");
  std::filesystem::remove(base.string() + ".err");
  return r;
}

std::vector<std::string> CsvColumn(const std::filesystem::path& csv, const std::string& column) {
  std::istringstream lines(Slurp(csv));
  auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    return cells;
  };
  std::string line;
  if (!std::getline(lines, line)) return {};
  const std::vector<std::string> header = split(line);
  const auto at = std::find(header.begin(), header.end(), column);
  if (at == header.end()) return {};
  const size_t index = static_cast<size_t>(at - header.begin());
  std::vector<std::string> out;
  while (std::getline(lines, line)) {
    const std::vector<std::string> cells = split(line);
    out.push_back(index < cells.size() ? cells[index] : std::string());
  }
  return out;
}

}  // namespace doe::testing
