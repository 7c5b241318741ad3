#include "tools/doe/sweep_slurm.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>
#include <wordexp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "core/error.h"
#include "core/text.h"

namespace doe::cli {

namespace {

// Slurm's default MaxArraySize is 1001 (indices 0..1000); larger sweeps get several arrays.
constexpr size_t kMaxArrayTasks = 1000;

// "JobState=RUNNING" style fields of one `scontrol -o` line.
std::map<std::string, std::string> Fields(const std::string& line) {
  std::map<std::string, std::string> fields;
  std::istringstream in(line);
  std::string token;
  while (in >> token) {
    const size_t eq = token.find('=');
    if (eq != std::string::npos) fields[token.substr(0, eq)] = token.substr(eq + 1);
  }
  return fields;
}

bool IsRunningState(const std::string& state) {
  return state == "RUNNING" || state == "COMPLETING" || state == "CONFIGURING" || state == "STAGE_OUT";
}

std::string LastLines(const std::filesystem::path& path, int lines) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return "";
  std::string text;
  try {
    text = ReadTextFile(path);
  } catch (const InputError&) {
    return "";
  }
  std::vector<std::string> all;
  std::istringstream in(TrimEnd(text));
  for (std::string line; std::getline(in, line);) all.push_back(line);
  const size_t first = all.size() > static_cast<size_t>(lines) ? all.size() - static_cast<size_t>(lines) : 0;
  std::string indented;
  for (size_t i = first; i < all.size(); ++i) indented += "      | " + all[i] + "\n";
  return indented;
}

}  // namespace

bool ProcessResult::Ok() const { return status >= 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0; }

ProcessResult RunProcess(const std::vector<std::string>& argv) {
  ProcessResult result;
  int out_pipe[2], err_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0) return result;
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) {
    ::close(out_pipe[0]), ::close(out_pipe[1]);
    return result;
  }
  std::vector<std::string> args = argv;
  std::vector<char*> cargs;
  for (std::string& a : args) cargs.push_back(a.data());
  cargs.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    for (int fd : {out_pipe[0], out_pipe[1], err_pipe[0], err_pipe[1]}) ::close(fd);
    return result;
  }
  if (pid == 0) {
    ::dup2(out_pipe[1], 1);
    ::dup2(err_pipe[1], 2);
    ::execvp(cargs[0], cargs.data());
    std::fprintf(stderr, "cannot run %s: %s\n", cargs[0], std::strerror(errno));
    ::_exit(127);
  }
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&result.out, &result.err};
  int open_fds = 2;
  char buf[4096];
  while (open_fds > 0) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = ::read(fds[i].fd, buf, sizeof(buf));
      if (n > 0) {
        sinks[i]->append(buf, static_cast<size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  for (const pollfd& p : fds)
    if (p.fd >= 0) ::close(p.fd);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return result;
  }
  result.status = status;
  return result;
}

std::vector<std::string> SplitShellWords(const std::string& text, const std::string& what) {
  wordexp_t words{};
  const int rc = ::wordexp(text.c_str(), &words, WRDE_NOCMD);
  if (rc != 0) {
    if (rc == WRDE_NOSPACE) ::wordfree(&words);
    const char* why = rc == WRDE_BADCHAR  ? "an unquoted | & ; < > ( ) { } or newline"
                      : rc == WRDE_CMDSUB ? "a command substitution, which is not run"
                      : rc == WRDE_SYNTAX ? "unbalanced quotes"
                                          : "cannot be split into words";
    throw InputError(what + " '" + text + "': " + why);
  }
  std::vector<std::string> out(words.we_wordv, words.we_wordv + words.we_wordc);
  ::wordfree(&words);
  return out;
}

std::string ShellQuote(const std::string& word) {
  std::string quoted = "'";
  for (char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

SlurmEngine::SlurmEngine(SlurmOptions options) : options_(std::move(options)) {
  for (const char* tool : {"sbatch", "squeue", "scancel", "scontrol"}) {
    const ProcessResult r = RunProcess({"sh", "-c", std::string("command -v ") + tool});
    if (!r.Ok())
      throw InputError(std::string("--engine slurm: ") + tool +
                       " is not on PATH (install Slurm's client tools, e.g. Debian's slurm-client; "
                       "tools/slurm_local.sh starts a one-node cluster on this machine)");
  }
  slurm_args_ = SplitShellWords(options_.slurm_args, "--slurm-args");
  std::error_code ec;
  std::filesystem::create_directories(Folder(), ec);
  if (ec) throw InputError(Folder().string() + ": cannot create: " + ec.message());
}

std::string SlurmEngine::JobName() const {
  // Unique per sweep folder, so that squeue -n finds this sweep's tasks and no one else's.
  const std::string path = std::filesystem::absolute(options_.out).lexically_normal().string();
  char buf[20];
  std::snprintf(buf, sizeof(buf), "%08llx", static_cast<unsigned long long>(Fnv1a64(path) & 0xffffffffull));
  return "doe-sweep-" + std::string(buf);
}

std::map<std::pair<std::string, std::string>, std::string> SlurmEngine::TaskTable() const {
  std::map<std::pair<std::string, std::string>, std::string> table;
  const auto path = Folder() / "arrays.tsv";
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return table;
  std::istringstream in(ReadTextFile(path));
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    std::string array, task, id;
    if (std::getline(fields, array, '\t') && std::getline(fields, task, '\t') && std::getline(fields, id))
      table[{array, task}] = id;
  }
  return table;
}

std::vector<SlurmTaskState> SlurmEngine::Queue() const {
  // With -r every task of an array is listed on its own line, pending ones included.
  ProcessResult r;
  for (int attempt = 0;; ++attempt) {
    r = RunProcess({"squeue", "-h", "-r", "-n", JobName(), "-o", "%F|%K|%T"});
    if (r.Ok()) break;
    if (attempt + 1 >= options_.squeue_attempts)
      throw InputError("squeue failed: " + TrimEnd(r.err) +
                       "; the sweep's arrays may still be running: run the same command again to resume "
                       "(scancel -n " + JobName() + " cancels them)");
    std::this_thread::sleep_for(std::chrono::seconds(2));
  }
  std::vector<SlurmTaskState> queue;
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    SlurmTaskState s;
    if (std::getline(fields, s.array, '|') && std::getline(fields, s.task, '|') && std::getline(fields, s.state))
      queue.push_back(s);
  }
  return queue;
}

std::vector<std::string> SlurmEngine::ActiveArrays() const {
  std::set<std::string> mine;
  for (const auto& [key, id] : TaskTable()) mine.insert(key.first);
  if (mine.empty()) return {};
  std::set<std::string> active;
  for (const SlurmTaskState& s : Queue())
    if (mine.count(s.array)) active.insert(s.array);
  return {active.begin(), active.end()};
}

std::vector<std::string> SlurmEngine::Submit(const std::vector<SlurmTask>& tasks) {
  std::vector<std::string> arrays;
  const std::filesystem::path jobs = options_.out / "jobs";
  int script_number = 0;
  std::error_code ec;
  while (std::filesystem::exists(Folder() / ("array-" + std::to_string(script_number) + ".sh"), ec)) ++script_number;
  for (size_t first = 0; first < tasks.size(); first += kMaxArrayTasks) {
    const size_t n = std::min(kMaxArrayTasks, tasks.size() - first);
    std::ostringstream script;
    script << "#!/bin/bash\n# doe sweep " << options_.out.string() << ": written by doe " << DOE_VERSION
           << ". Task i runs the i-th job below; its output goes to the job's .log, and its .done file\n"
           << "# (the fingerprint of its inputs) is written when the run succeeds.\n"
           << "jobs=" << ShellQuote(jobs.string()) << "\n"
           << "case \"${SLURM_ARRAY_TASK_ID:-}\" in\n";
    for (size_t i = 0; i < n; ++i) {
      const SlurmTask& t = tasks[first + i];
      script << "  " << i << ") id=" << ShellQuote(t.job->id) << " fingerprint=" << t.fingerprint << "\n     set --";
      std::vector<std::string> args = {options_.doe.string(), "run", t.job->scene.string(), "-o",
                                       (jobs / t.job->id).string(), "--force", "--threads",
                                       std::to_string(options_.threads), "--overlays", "0", "-q"};
      args.insert(args.end(), t.job->run_arguments.begin(), t.job->run_arguments.end());
      for (const std::string& a : args) script << " " << ShellQuote(a);
      script << " ;;\n";
    }
    script << "  *) echo \"doe sweep: no task '${SLURM_ARRAY_TASK_ID:-}' in $0\" >&2; exit 2 ;;\n"
           << "esac\n"
           << "rm -f \"$jobs/$id.done\"\n"
           << "\"$@\" >\"$jobs/$id.log\" 2>&1\n"
           << "rc=$?\n"
           << "if [ \"$rc\" -eq 0 ]; then\n"
           << "  printf '%s\\n' \"$fingerprint\" >\"$jobs/.$id.done.tmp\" && mv -f \"$jobs/.$id.done.tmp\" "
              "\"$jobs/$id.done\" || rc=1\n"
           << "fi\n"
           << "echo \"doe sweep: job $id: doe run exited with $rc\"\n"
           << "exit \"$rc\"\n";
    const auto script_path = Folder() / ("array-" + std::to_string(script_number++) + ".sh");
    WriteTextFileAtomic(script_path, script.str());
    std::vector<std::string> argv = {"sbatch", "--parsable"};
    argv.insert(argv.end(), slurm_args_.begin(), slurm_args_.end());
    argv.insert(argv.end(), {"--array=0-" + std::to_string(n - 1), "--cpus-per-task=" + std::to_string(options_.threads),
                             "--job-name=" + JobName(), "--output=" + (Folder() / "%A_%a.out").string(),
                             "--chdir=" + options_.out.string(), script_path.string()});
    const ProcessResult r = RunProcess(argv);
    if (!r.Ok()) {
      std::string message = TrimEnd(r.err.empty() ? r.out : r.err);
      if (message.empty()) message = "exit status " + std::to_string(WIFEXITED(r.status) ? WEXITSTATUS(r.status) : -1);
      std::string submitted;
      for (const std::string& a : arrays) submitted += " " + a;
      throw InputError("sbatch refused the sweep's array: " + message +
                       (arrays.empty() ? std::string() : " (arrays already submitted:" + submitted + ")"));
    }
    std::string id = TrimEnd(r.out);
    id = id.substr(0, id.find(';'));
    if (id.empty() || !std::all_of(id.begin(), id.end(), [](char c) { return c >= '0' && c <= '9'; }))
      throw InputError("sbatch --parsable printed '" + TrimEnd(r.out) + "', not a job id");
    std::ofstream table(Folder() / "arrays.tsv", std::ios::app);
    for (size_t i = 0; i < n; ++i) table << id << "\t" << i << "\t" << tasks[first + i].job->id << "\n";
    table.close();
    if (!table) throw InputError((Folder() / "arrays.tsv").string() + ": cannot write");
    arrays.push_back(id);
  }
  return arrays;
}

void SlurmEngine::Cancel(const std::vector<std::string>& arrays) const {
  if (arrays.empty()) return;
  std::vector<std::string> argv = {"scancel"};
  argv.insert(argv.end(), arrays.begin(), arrays.end());
  RunProcess(argv);
}

bool SlurmEngine::Wait(const std::vector<std::string>& arrays, const std::vector<SlurmTask>& tasks,
                       const std::function<bool(const std::string&)>& is_done, const std::atomic<int>& stop) {
  const std::set<std::string> mine(arrays.begin(), arrays.end());
  const auto table = TaskTable();
  std::string list;
  for (const std::string& a : arrays) list += (list.empty() ? "" : ", ") + a;
  std::optional<SlurmProgress> shown;
  const auto start = std::chrono::steady_clock::now();
  while (true) {
    if (stop.load() != 0) {
      Cancel(arrays);
      return false;
    }
    const std::vector<SlurmTaskState> queue = Queue();
    SlurmProgress p;
    std::set<std::string> queued;
    for (const SlurmTaskState& s : queue) {
      if (!mine.count(s.array)) continue;
      const auto it = table.find({s.array, s.task});
      if (it != table.end()) queued.insert(it->second);
      (IsRunningState(s.state) ? p.running : p.pending)++;
    }
    for (const SlurmTask& t : tasks) {
      if (is_done(t.job->id)) ++p.done;
      else if (!queued.count(t.job->id)) ++p.failed;
    }
    if (!options_.quiet && (!shown || !(*shown == p))) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::fprintf(stderr, "doe sweep: slurm array %s, %.0f s: %d / %zu done, %d running, %d pending, %d failed\n",
                   list.c_str(), s, p.done, tasks.size(), p.running, p.pending, p.failed);
      shown = p;
    }
    if (p.running + p.pending == 0) return true;
    // Sleep in short steps so that Ctrl-C is answered at once.
    const auto wake = std::chrono::steady_clock::now() + std::chrono::duration<double>(options_.poll_seconds);
    while (stop.load() == 0 && std::chrono::steady_clock::now() < wake)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

std::map<std::string, SlurmTaskState> SlurmEngine::FinalStates(const std::vector<std::string>& arrays) const {
  std::map<std::string, SlurmTaskState> states;
  const auto table = TaskTable();
  for (const std::string& array : arrays) {
    const ProcessResult r = RunProcess({"scontrol", "-o", "show", "job", array});
    if (!r.Ok()) continue;  // no longer listed
    std::istringstream in(r.out);
    for (std::string line; std::getline(in, line);) {
      auto f = Fields(line);
      SlurmTaskState s{f["ArrayJobId"], f["ArrayTaskId"], f["JobState"], f["ExitCode"]};
      const auto it = table.find({s.array, s.task});
      if (it != table.end()) states[it->second] = s;
    }
  }
  return states;
}

std::string SlurmEngine::LogTail(const std::string& job_id, const SlurmTaskState* state, int lines) const {
  std::string tail;
  const auto log = options_.out / "jobs" / (job_id + ".log");
  if (std::string t = LastLines(log, lines); !t.empty()) tail += "    " + log.string() + ":\n" + t;
  if (state) {
    const auto out = Folder() / (state->array + "_" + state->task + ".out");
    if (std::string t = LastLines(out, lines); !t.empty()) tail += "    " + out.string() + ":\n" + t;
  }
  return tail;
}

}  // namespace doe::cli
