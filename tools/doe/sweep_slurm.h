// The Slurm engine of `doe sweep` (--engine slurm): the sweep's unfinished jobs as one job array
// (`sbatch --array`, one task per job), each task the same `doe run` a local worker runs, into the same
// OUT/jobs/<id>/ layout on a filesystem the nodes share. A task writes its job's .done fingerprint
// itself when its run succeeds, so a sweep whose waiting process died (or that was only submitted)
// is collected or resumed from the files alone.
//
// OUT/slurm/ holds the engine's records: arrays.tsv (one line per task ever submitted: array job id,
// task index, sweep job id), the batch scripts, Slurm's own output of each task (<array>_<task>.out;
// the run's output goes to OUT/jobs/<id>.log as with the local engine) and manifest.txt (the manifest
// the sweep was started with, for `doe sweep --collect OUT`).
#pragma once

#include <atomic>
#include <functional>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "tools/doe/sweep_manifest.h"

namespace doe::cli {

// One job handed to Slurm: its sweep id, what it runs and the fingerprint its .done file gets.
struct SlurmTask {
  const SweepJob* job = nullptr;
  std::string fingerprint;
};

// A task's state as the scheduler reports it.
struct SlurmTaskState {
  std::string array, task;  // array job id, task index
  std::string state;        // PENDING, RUNNING, COMPLETED, FAILED, CANCELLED, TIMEOUT, NODE_FAIL, ...
  std::string exit_code;    // "code:signal" once finished, empty before
};

// Counts shown while waiting.
struct SlurmProgress {
  int done = 0, running = 0, pending = 0, failed = 0;
  bool operator==(const SlurmProgress&) const = default;
};

struct SlurmOptions {
  std::filesystem::path out;        // the sweep folder
  std::filesystem::path doe;        // the doe binary every node runs (an absolute path)
  int threads = 1;                  // --cpus-per-task and doe run --threads
  std::string slurm_args;           // extra sbatch arguments, split as a shell splits words
  double poll_seconds = 1.0;        // squeue polling interval while waiting
  int squeue_attempts = 10;         // squeue failures (2 s apart) before giving up
  bool quiet = false;
};

class SlurmEngine {
 public:
  // InputError if sbatch, squeue or scancel is not on PATH, or slurm_args do not split.
  explicit SlurmEngine(SlurmOptions options);

  // Arrays of this sweep folder (OUT/slurm/arrays.tsv) that still have tasks queued or running.
  std::vector<std::string> ActiveArrays() const;

  // Submits the tasks as job arrays of at most 1000 tasks (Slurm's default MaxArraySize is 1001); returns
  // their job ids. InputError with sbatch's own message
  // when it refuses (a bad --slurm-args, an unknown partition, an array over MaxArraySize).
  std::vector<std::string> Submit(const std::vector<SlurmTask>& tasks);

  // Polls until no task of `arrays` is queued or running, reporting the counts on stderr whenever they
  // change (`done` counts .done files: `is_done` tells whether a job id has finished). A set `stop`
  // cancels the arrays (scancel) and returns false.
  bool Wait(const std::vector<std::string>& arrays, const std::vector<SlurmTask>& tasks,
            const std::function<bool(const std::string&)>& is_done, const std::atomic<int>& stop);

  // The scheduler's final state of every task of `arrays`, by sweep job id (scontrol; empty for tasks
  // it no longer lists, which it keeps for MinJobAge, 300 s by default).
  std::map<std::string, SlurmTaskState> FinalStates(const std::vector<std::string>& arrays) const;

  // The last lines of a job's run log and of Slurm's own output for its task, for failure reports.
  std::string LogTail(const std::string& job_id, const SlurmTaskState* state, int lines = 8) const;

  // Array job id and task index -> sweep job id, from arrays.tsv.
  std::map<std::pair<std::string, std::string>, std::string> TaskTable() const;

  void Cancel(const std::vector<std::string>& arrays) const;

 private:
  std::filesystem::path Folder() const { return options_.out / "slurm"; }
  std::string JobName() const;
  std::vector<SlurmTaskState> Queue() const;  // this folder's tasks in squeue

  SlurmOptions options_;
  std::vector<std::string> slurm_args_;
};

// Runs argv (PATH searched) and returns its exit status (as from waitpid; -1 if it could not start),
// standard output and standard error.
struct ProcessResult {
  int status = -1;
  std::string out, err;
  bool Ok() const;
};
ProcessResult RunProcess(const std::vector<std::string>& argv);

// Splits `text` into words as a POSIX shell does (quotes, backslashes, variables), without running
// commands; InputError naming `what` for unbalanced quotes or a command substitution.
std::vector<std::string> SplitShellWords(const std::string& text, const std::string& what);

// Quotes a word for a POSIX shell.
std::string ShellQuote(const std::string& word);

}  // namespace doe::cli
