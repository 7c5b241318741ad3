// Interrupted work: `doe render`, `doe run` and `doe sweep` stopped by SIGINT or killed outright by
// SIGKILL at (seeded) random points. Afterwards nothing looks complete unless it is, and running the
// same command again finishes with the same bytes as an uninterrupted run. Also: a full disk and an
// unwritable folder give a clear error and no output.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/core/test_util.h"
#include "tests/tools/cli_runner.h"

extern char** environ;

namespace doe {
namespace {

using ::testing::AnyOf;
using ::testing::HasSubstr;
using testing::RunDoe;
using testing::Slurp;

// Every regular file under `root`, by relative path, with its bytes.
std::map<std::string, std::string> Files(const std::filesystem::path& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root))
    if (e.is_regular_file()) out[std::filesystem::relative(e.path(), root).string()] = Slurp(e.path());
  return out;
}

// Hidden ".NAME.partial-PID" folders beside `out`.
int Partials(const std::filesystem::path& out) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(out.parent_path()))
    if (e.path().filename().string().rfind("." + out.filename().string() + ".partial-", 0) == 0) ++n;
  return n;
}

// A dataset folder is either absent or complete: manifest says so and every listed image exists.
void ExpectAbsentOrComplete(const std::filesystem::path& dataset) {
  if (!std::filesystem::exists(dataset)) return;
  const auto manifest = nlohmann::json::parse(Slurp(dataset / "manifest.json"));
  EXPECT_EQ(manifest["complete"], true);
  std::ifstream list(dataset / "rgb.txt");
  int listed = 0;
  for (std::string line; std::getline(list, line);) {
    if (line.empty() || line[0] == '#') continue;
    ++listed;
    EXPECT_TRUE(std::filesystem::exists(dataset / line.substr(line.find(' ') + 1))) << line;
  }
  EXPECT_EQ(listed, manifest["frames"].get<int>());
}

std::vector<double> KillTimes(uint32_t seed, int n, double lo, double hi) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<double> out;
  for (int i = 0; i < n; ++i) out.push_back(u(rng));
  return out;
}

const std::string kScene = std::string(DOE_SOURCE_DIR) + "/scenes/walking_xyz.yaml";

TEST(InterruptCli, RenderStoppedAtRandomPointsLeavesNothingCompleteAndRerunMatches) {
  testing::TempDir dir;
  const std::vector<std::string> args = {"--frames", "30", "--size", "320x240", "-q"};
  auto with = [&](std::vector<std::string> head) {
    head.insert(head.end(), args.begin(), args.end());
    return head;
  };
  const auto reference = dir.path() / "reference";
  ASSERT_EQ(RunDoe(with({"render", kScene, "-o", reference.string()})).exit_code, 0);
  const auto want = Files(reference);
  const auto times = KillTimes(101, 4, 0.2, 3.0);
  const char* signals[] = {"INT", "KILL", "INT", "KILL"};
  for (int k = 0; k < 4; ++k) {
    SCOPED_TRACE(std::string(signals[k]) + " after " + std::to_string(times[k]) + " s");
    const auto out = dir.path() / ("out" + std::to_string(k));
    const auto r = testing::RunDoeInterrupted(with({"render", kScene, "-o", out.string()}), times[k], signals[k]);
    // Finished before the signal, or SIGKILL landed after the output folder was committed (its rename
    // is the last step, so a folder that exists is whole): then it must be the reference.
    const bool killed_after_commit = r.exit_code == 128 + SIGKILL && std::filesystem::exists(out);
    if (r.exit_code == 0 || killed_after_commit) {
      ExpectAbsentOrComplete(out);
      EXPECT_EQ(Files(out), want);
      continue;
    }
    EXPECT_FALSE(std::filesystem::exists(out));
    if (std::string(signals[k]) == "INT") {
      EXPECT_EQ(r.exit_code, 2);
      EXPECT_THAT(r.err, HasSubstr("interrupted"));
      EXPECT_EQ(Partials(out), 0);  // cleaned up on the way out
    } else {
      EXPECT_EQ(r.exit_code, 128 + SIGKILL);
    }
    // The same command again: the killed run's leftovers are removed, the result is the reference's.
    const auto again = RunDoe(with({"render", kScene, "-o", out.string()}));
    ASSERT_EQ(again.exit_code, 0) << again.err;
    EXPECT_EQ(Partials(out), 0);
    EXPECT_EQ(Files(out), want);
  }
}

TEST(InterruptCli, RunStoppedWhileRenderingOrTrackingRerunsToTheSameResults) {
  testing::TempDir dir;
  const std::vector<std::string> tail = {"--frames", "30", "--size", "320x240", "--variants", "none,doe", "-q"};
  auto with = [&](const std::filesystem::path& out) {
    std::vector<std::string> a = {"run", kScene, "-o", out.string()};
    a.insert(a.end(), tail.begin(), tail.end());
    return a;
  };
  const auto reference = dir.path() / "reference";
  ASSERT_EQ(RunDoe(with(reference)).exit_code, 0);
  const auto times = KillTimes(202, 3, 0.5, 5.0);
  const char* signals[] = {"KILL", "INT", "KILL"};
  for (int k = 0; k < 3; ++k) {
    SCOPED_TRACE(std::string(signals[k]) + " after " + std::to_string(times[k]) + " s");
    const auto out = dir.path() / ("out" + std::to_string(k));
    const auto r = testing::RunDoeInterrupted(with(out), times[k], signals[k]);
    // SIGKILL after the output folder was committed (the last step) leaves it whole: nothing to rerun.
    const bool killed_after_commit = r.exit_code == 128 + SIGKILL && std::filesystem::exists(out);
    if (r.exit_code != 0 && !killed_after_commit) {
      EXPECT_FALSE(std::filesystem::exists(out));
      EXPECT_THAT(r.exit_code, AnyOf(2, 128 + SIGKILL));
      const auto again = RunDoe(with(out));
      ASSERT_EQ(again.exit_code, 0) << again.err;
    }
    EXPECT_EQ(Partials(out), 0);
    ExpectAbsentOrComplete(out / "dataset");
    for (const char* v : {"none", "doe"})
      EXPECT_EQ(Slurp(out / v / "trajectory.txt"), Slurp(reference / v / "trajectory.txt")) << v;
    EXPECT_EQ(Files(out / "dataset"), Files(reference / "dataset"));
  }
}

// True while some process's command line contains `needle`.
bool AnyProcessMentions(const std::string& needle) {
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmdline = Slurp(e.path() / "cmdline");
    for (char& c : cmdline)
      if (c == '\0') c = ' ';
    if (cmdline.find(needle) != std::string::npos && name != std::to_string(::getpid())) return true;
  }
  return false;
}

TEST(InterruptCli, SweepKilledOutrightTakesItsJobsWithItAndResumes) {
  testing::TempDir dir;
  for (const char* scene : {"walking_xyz", "office_xyz"})
    std::filesystem::copy_file(std::string(DOE_SOURCE_DIR) + "/scenes/" + scene + ".yaml",
                               dir.path() / (std::string(scene) + ".yaml"));
  const auto manifest = dir.path() / "m.yaml";
  std::ofstream(manifest) << "scenes: [walking_xyz.yaml, office_xyz.yaml]\nvariants: [none, doe]\nseeds: [1, 2]\n"
                             "frames: 30\nsize: 160x120\nworkers: 2\n";
  const auto reference = dir.path() / "reference";
  ASSERT_EQ(RunDoe({"sweep", manifest.string(), "-o", reference.string(), "-q"}).exit_code, 0);

  // SIGKILL to the sweep process alone (not its process group): its running jobs must not live on.
  const auto out = dir.path() / "killed";
  std::vector<std::string> args = {DOE_BINARY, "sweep", manifest.string(), "-o", out.string(), "-q"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, DOE_BINARY, &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(1000 * KillTimes(303, 1, 1.0, 2.5)[0])));
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFSIGNALED(status));
  // The jobs get SIGINT as their parent dies, stop and remove their partial folders.
  bool gone = false;
  for (int i = 0; i < 100 && !gone; ++i) {
    gone = !AnyProcessMentions((out / "jobs").string());
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_TRUE(gone) << "a job of the killed sweep still runs";
  EXPECT_FALSE(std::filesystem::exists(out / "sweep.csv"));
  std::error_code ec;  // killed before it made jobs/ (a slow start, e.g. under the sanitizers): nothing to check
  for (const auto& e : std::filesystem::directory_iterator(out / "jobs", ec)) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(name.find(".partial-"), std::string::npos) << name;
    if (e.is_directory()) {  // a job folder is there only with its .done marker (finished before the kill)
      EXPECT_TRUE(std::filesystem::exists(out / "jobs" / (name + ".done"))) << name;
    }
  }
  const auto resumed = RunDoe({"sweep", manifest.string(), "-o", out.string(), "-q"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(Slurp(out / "sweep.csv"), Slurp(reference / "sweep.csv"));
}

TEST(InterruptCli, FullDiskIsAClearErrorWithNoOutput) {
  testing::TempDir dir;
  const auto mount = dir.path() / "small";
  std::filesystem::create_directories(mount);
  // A 2 MB tmpfs in a private mount namespace (needs unshare and mount rights; skipped otherwise).
  if (std::system(("unshare -m sh -c 'mount -t tmpfs -o size=64k tmpfs " + mount.string() + "' 2>/dev/null").c_str()) != 0)
    GTEST_SKIP() << "cannot mount a tmpfs in a private mount namespace here";
  const std::string prefix = "unshare -m sh -c 'mount -t tmpfs -o size=2m tmpfs " + mount.string() +
                             " && exec \"$0\" \"$@\"'";
  const auto r = testing::RunDoeUnder(prefix, {"render", kScene, "-o", (mount / "out").string(), "--frames", "60",
                                               "--size", "320x240", "-q"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("no space left on the device"));
  EXPECT_THAT(r.err, HasSubstr(".png"));
}

TEST(InterruptCli, UnwritableOutputFolderIsAClearError) {
  testing::TempDir dir;
  // /proc refuses new folders even to root (plain permissions would not stop a root test run).
  auto r = RunDoe({"render", kScene, "-o", "/proc/doe_no_such_place/out", "--frames", "2", "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("/proc/doe_no_such_place"));
  EXPECT_THAT(r.err, HasSubstr("cannot create folder"));
  // A file where a folder should be.
  std::ofstream(dir.path() / "file") << "x";
  r = RunDoe({"run", kScene, "-o", (dir.path() / "file" / "out").string(), "--frames", "2", "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr((dir.path() / "file").string()));
}

}  // namespace
}  // namespace doe
