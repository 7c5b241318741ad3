#include "core/output_folder.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <fstream>
#include <string>
#include <system_error>

#include "core/error.h"

namespace doe {

namespace {

// Whether `pid` is a running process: not gone, and not a zombie (a killed process whose parent has
// not reaped it yet still answers kill(pid, 0)).
bool ProcessRuns(pid_t pid) {
  if (::kill(pid, 0) != 0 && errno == ESRCH) return false;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return true;  // no /proc: trust kill()
  const size_t close = line.rfind(')');       // "pid (name) S ...": the name may hold spaces and parentheses
  return close == std::string::npos || close + 2 >= line.size() || line[close + 2] != 'Z';
}

// Removes ".NAME.partial-PID" folders beside `final_path` whose process is gone (a run killed with
// SIGKILL, or a machine that went down): they can never be committed. A live PID is left alone.
void RemoveStalePartials(const std::filesystem::path& final_path) {
  const std::string prefix = "." + final_path.filename().string() + ".partial-";
  std::error_code ec;
  std::filesystem::directory_iterator it(final_path.parent_path(), ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    long pid = 0;
    const char* first = name.data() + prefix.size();
    const char* last = name.data() + name.size();
    const auto [ptr, err] = std::from_chars(first, last, pid);
    if (err != std::errc() || ptr != last || pid <= 0) continue;
    if (ProcessRuns(static_cast<pid_t>(pid))) continue;
    std::error_code ignored;
    std::filesystem::remove_all(it->path(), ignored);
  }
}

}  // namespace

OutputFolder::OutputFolder(const std::filesystem::path& final_path, bool force) {
  std::error_code ec;
  final_ = std::filesystem::absolute(final_path, ec);
  if (std::filesystem::exists(final_, ec) && !force)
    throw InputError(final_.string() + ": exists (use --force to replace it)");
  partial_ = final_.parent_path() / ("." + final_.filename().string() + ".partial-" + std::to_string(::getpid()));
  RemoveStalePartials(final_);
  std::filesystem::remove_all(partial_, ec);
  std::filesystem::create_directories(partial_, ec);
  if (ec) throw InputError(partial_.string() + ": cannot create folder: " + ec.message());
}

OutputFolder::~OutputFolder() {
  if (committed_) return;
  std::error_code ec;
  std::filesystem::remove_all(partial_, ec);
}

std::filesystem::path OutputFolder::Subfolder(const std::string& name) const {
  const std::filesystem::path sub = partial_ / name;
  std::error_code ec;
  std::filesystem::create_directories(sub, ec);
  if (ec) throw InputError(sub.string() + ": cannot create folder: " + ec.message());
  return sub;
}

void OutputFolder::Commit() {
  std::error_code ec;
  if (std::filesystem::exists(final_, ec)) std::filesystem::remove_all(final_, ec);
  std::filesystem::rename(partial_, final_, ec);
  if (ec) throw InputError(final_.string() + ": cannot move the finished output into place: " + ec.message());
  committed_ = true;
}

}  // namespace doe
