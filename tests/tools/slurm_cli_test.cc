// `doe sweep --engine slurm` on a real one-node Slurm cluster (tools/slurm_local.sh, started and
// stopped by ctest's `slurm` fixture; SLURM_CONF names it): the same tables as the local engine, a task
// cancelled with scancel reported and completed by a rerun or by --retries, a rerun after the waiting
// process was killed, --submit-only and --collect, Ctrl-C cancelling the array, and sbatch's own
// message for bad --slurm-args. Skipped, with the reason, where no cluster answers.
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>
#include <string>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/core/test_util.h"
#include "tests/tools/cli_runner.h"

namespace doe {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing::RunDoe;
using testing::Slurp;

// Runs a shell command; its standard output, and its exit status in `status`.
std::string Shell(const std::string& command, int* status = nullptr) {
  std::string out;
  FILE* p = ::popen((command + " 2>/dev/null").c_str(), "r");
  if (!p) return out;
  char buf[512];
  while (size_t n = std::fread(buf, 1, sizeof(buf), p)) out.append(buf, n);
  const int s = ::pclose(p);
  if (status) *status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  return out;
}

// Tasks of doe sweeps in the queue, as "id state" lines.
std::string SweepTasks(const std::string& state_filter = "") {
  return Shell("squeue -h -r " + (state_filter.empty() ? "" : "-t " + state_filter + " ") +
               "-o '%i %T %j' | grep ' doe-sweep-'");
}

// The first running task of a doe sweep ("123_4"), waiting up to `seconds` for one to start.
std::string WaitForRunningTask(double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    const std::string running = SweepTasks("RUNNING");
    if (!running.empty()) return running.substr(0, running.find(' '));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return "";
}

// Cancels a running task of the sweep in `out` once its run has started (its log file exists: a task
// cancelled while slurmd is still launching it can be missed), and again until Slurm no longer lists it
// as running. Returns the task ("123_4"), or "" if none started within a minute.
std::string CancelARunningTask(const std::filesystem::path& out) {
  const std::string task = WaitForRunningTask(60);
  if (task.empty()) return task;
  std::string job;
  std::istringstream table(Slurp(out / "slurm" / "arrays.tsv"));
  for (std::string array, index, id; std::getline(table, array, '\t') && std::getline(table, index, '\t') &&
                                      std::getline(table, id);)
    if (array + "_" + index == task) job = id;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!job.empty() && !std::filesystem::exists(out / "jobs" / (job + ".log")) &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  for (int attempt = 0; attempt < 10; ++attempt) {
    Shell("scancel " + task);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    if (Shell("squeue -h -r -t RUNNING -o %i | grep -x " + task).empty()) break;
  }
  return task;
}

class SlurmCli : public ::testing::Test {
 protected:
  void SetUp() override {
    int status = -1;
    Shell("sinfo -h -o %T", &status);
    if (status != 0) {
      GTEST_SKIP() << "no Slurm cluster answers (SLURM_CONF=" << (std::getenv("SLURM_CONF") ? std::getenv("SLURM_CONF") : "")
                   << "): ctest starts one with tools/slurm_local.sh where Slurm is installed (tools/setup.sh)";
    }
    for (const char* scene : {"walking_xyz", "office_xyz"})
      std::filesystem::copy_file(std::string(DOE_SOURCE_DIR) + "/scenes/" + scene + ".yaml",
                                 dir.path() / (std::string(scene) + ".yaml"));
    // The small sweep: 2 scenes x 2 seeds, 60 frames at 320x240.
    std::ofstream(Manifest()) << "scenes: [walking_xyz.yaml, office_xyz.yaml]\nvariants: [none, doe, oracle]\n"
                                 "seeds: [1, 2]\nframes: 60\nsize: 320x240\nworkers: 2\n";
  }
  void TearDown() override {
    // Nothing of this test may keep running into the next one.
    const std::string left = SweepTasks();
    if (!left.empty()) Shell("scancel -n $(squeue -h -o %j | grep doe-sweep- | sort -u | tr '\\n' ',')");
    // A task cancelled as it started can outlive its listing in squeue for a moment, and its `doe run`
    // would recreate OUT/jobs after the folder is removed: wait until no process works in the folder.
    // (The pattern's first character in brackets, so that it does not match the shell running pgrep.)
    const std::string out = Out().string();
    const std::string pattern = "'[" + out.substr(0, 1) + "]" + out.substr(1) + "'";
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    int status = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      Shell("pgrep -f " + pattern, &status);
      if (status != 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  }
  std::filesystem::path Manifest() const { return dir.path() / "m.yaml"; }
  std::filesystem::path Out() const { return dir.path() / "out"; }
  std::vector<std::string> Sweep(std::vector<std::string> extra = {}) const {
    std::vector<std::string> args = {"sweep", Manifest().string(), "-o", Out().string(), "--engine", "slurm"};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }
  testing::TempDir dir;
};

TEST_F(SlurmCli, GivesTheLocalEnginesTables) {
  const auto local = RunDoe({"sweep", Manifest().string(), "-o", (dir.path() / "local").string(), "-q"});
  ASSERT_EQ(local.exit_code, 0) << local.err;
  const auto r = RunDoe(Sweep());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("submitted 4 jobs as Slurm array"));
  EXPECT_THAT(r.err, HasSubstr("4 / 4 done, 0 running, 0 pending, 0 failed"));
  for (const char* table : {"sweep.csv", "sweep.md", "sweep.json"}) {
    const std::string expected = Slurp(dir.path() / "local" / table);
    ASSERT_FALSE(expected.empty()) << table;
    EXPECT_EQ(Slurp(Out() / table), expected) << table;
  }
  // The same job folders, logs and fingerprints as a local worker leaves.
  for (const char* id : {"walking_xyz__default__s1", "office_xyz__default__s2"}) {
    EXPECT_TRUE(std::filesystem::exists(Out() / "jobs" / id / "summary.json")) << id;
    EXPECT_EQ(Slurp(Out() / "jobs" / (std::string(id) + ".done")),
              Slurp(dir.path() / "local" / "jobs" / (std::string(id) + ".done")))
        << id;
  }
  // Nothing left to do: a rerun submits nothing.
  const auto again = RunDoe(Sweep());
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_THAT(again.err, HasSubstr("4 already finished, 0 to run"));
  EXPECT_THAT(again.err, Not(HasSubstr("submitted")));
}

TEST_F(SlurmCli, CancelledTaskIsReportedAndARerunCompletesIt) {
  auto sweep = std::async(std::launch::async, [&] { return RunDoe(Sweep()); });
  const std::string task = CancelARunningTask(Out());
  ASSERT_FALSE(task.empty()) << "no task started";
  const auto r = sweep.get();
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("1 of 4 jobs failed"));
  EXPECT_THAT(r.err, HasSubstr(": CANCELLED (array task " + task));
  EXPECT_THAT(r.err, HasSubstr("CANCELLED AT"));  // slurmstepd's line in the task's own output
  EXPECT_FALSE(std::filesystem::exists(Out() / "sweep.csv"));
  const auto rerun = RunDoe(Sweep());
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  EXPECT_THAT(rerun.err, HasSubstr("3 already finished, 1 to run"));
  EXPECT_TRUE(std::filesystem::exists(Out() / "sweep.csv"));
}

TEST_F(SlurmCli, RetriesResubmitACancelledTask) {
  auto sweep = std::async(std::launch::async, [&] { return RunDoe(Sweep({"--retries", "1"})); });
  const std::string task = CancelARunningTask(Out());
  ASSERT_FALSE(task.empty()) << "no task started";
  const auto r = sweep.get();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("resubmitting them"));
  EXPECT_THAT(r.err, HasSubstr("submitted 1 jobs as Slurm array"));
  EXPECT_THAT(r.err, HasSubstr("retry 1 of 1"));
  EXPECT_TRUE(std::filesystem::exists(Out() / "sweep.csv"));
}

TEST_F(SlurmCli, RerunAfterTheWaitingProcessWasKilledWaitsForItsArray) {
  const auto killed = testing::RunDoeInterrupted(Sweep(), 2.5, "KILL");
  ASSERT_EQ(killed.exit_code, 137) << killed.err;
  ASSERT_FALSE(SweepTasks().empty()) << "the array should outlive the waiting process";
  // The local engine must not run into the array's folders meanwhile.
  const auto local = RunDoe({"sweep", Manifest().string(), "-o", Out().string()});
  EXPECT_EQ(local.exit_code, 2);
  EXPECT_THAT(local.err, HasSubstr("still has tasks queued or running"));
  const auto r = RunDoe(Sweep());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("waiting for Slurm array"));
  EXPECT_TRUE(std::filesystem::exists(Out() / "sweep.csv"));
}

TEST_F(SlurmCli, SubmitOnlyThenCollect) {
  const auto submitted = RunDoe(Sweep({"--submit-only"}));
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  EXPECT_THAT(submitted.out, HasSubstr("doe sweep --collect " + Out().string()));
  EXPECT_FALSE(std::filesystem::exists(Out() / "sweep.csv"));
  auto collected = RunDoe({"sweep", "--collect", Out().string()});
  EXPECT_EQ(collected.exit_code, 3) << collected.err;  // still running
  EXPECT_THAT(collected.err, HasSubstr("run --collect again later"));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(180);
  while (collected.exit_code == 3 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::seconds(1));
    collected = RunDoe({"sweep", "--collect", Out().string()});
  }
  ASSERT_EQ(collected.exit_code, 0) << collected.err;
  EXPECT_THAT(collected.out, HasSubstr("| walking_xyz | doe |"));
  EXPECT_TRUE(std::filesystem::exists(Out() / "sweep.csv"));
  // --collect of a folder no Slurm sweep went into.
  const auto none = RunDoe({"sweep", "--collect", (dir.path() / "nothing").string()});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_THAT(none.err, HasSubstr("holds no sweep submitted with --engine slurm"));
}

TEST_F(SlurmCli, InterruptCancelsTheArray) {
  const auto r = testing::RunDoeInterrupted(Sweep(), 2.5, "INT");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("was cancelled; run the same command again to resume"));
  // scancel is asynchronous: the tasks leave the queue within a few seconds.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!SweepTasks().empty() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(SweepTasks(), "");
  EXPECT_FALSE(std::filesystem::exists(Out() / "sweep.csv"));
}

TEST_F(SlurmCli, BadSlurmArgsGiveSbatchsMessage) {
  auto r = RunDoe(Sweep({"--slurm-args", "--partition=no-such-partition"}));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("sbatch refused the sweep's array: sbatch: error: invalid partition specified: "
                               "no-such-partition"));
  r = RunDoe(Sweep({"--slurm-args", "--time='1:00"}));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--slurm-args '--time='1:00': unbalanced quotes"));
  r = RunDoe({"sweep", Manifest().string(), "-o", Out().string(), "--slurm-args", "--time=1:00"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("need --engine slurm"));
  EXPECT_EQ(SweepTasks(), "");
}

}  // namespace
}  // namespace doe
