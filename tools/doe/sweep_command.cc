// doe sweep MANIFEST -o OUT: scenes x seeds x option sets, each a `doe run` of the manifest's
// variants in its own process, N at a time; resumable (a job whose inputs did not change and that
// finished is skipped), aggregated into OUT/sweep.csv and OUT/sweep.md with mean and spread across
// seeds. OUT/jobs/<id>/ holds each run, OUT/jobs/<id>.log its output, OUT/jobs/<id>.done the
// fingerprint of its inputs once it finished. One sweep at a time per OUT (a lock file).
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>
#include <tbb/info.h>

#include "core/error.h"
#include "core/text.h"
#include "tools/doe/command.h"
#include "tools/doe/number_format.h"
#include "tools/doe/progress.h"
#include "tools/doe/run_report.h"
#include "tools/doe/sweep_manifest.h"
#include "tools/doe/sweep_slurm.h"

namespace doe::cli {

namespace {

std::atomic<int> g_sweep_signal{0};
extern "C" void OnSweepSignal(int sig) { g_sweep_signal.store(sig); }

struct SweepFlags {
  std::string manifest, output;
  int workers = 0;
  int threads = 1;
  bool quiet = false, json = false;
  std::string engine = "local";
  std::string slurm_args;
  int retries = 0;
  bool submit_only = false;
  std::string collect;  // --collect OUT
};

// FNV-1a, 64 bit, as hex: the fingerprint of a job's inputs.
std::string Fingerprint(const std::string& text) {
  char buf[20];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(Fnv1a64(text)));
  return buf;
}

std::string JobInputs(const SweepJob& job) {
  std::string text = std::string("doe ") + DOE_VERSION + "\n" + ReadTextFile(job.scene) + "\n";
  for (const std::string& a : job.run_arguments) text += a + "\n";
  return text;
}

// Holds an exclusive lock on OUT/.sweep.lock for the sweep's lifetime.
class SweepLock {
 public:
  explicit SweepLock(const std::filesystem::path& folder) {
    const auto path = folder / ".sweep.lock";
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw InputError(path.string() + ": cannot create the lock file: " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      char pid[32] = {0};
      const ssize_t n = ::pread(fd_, pid, sizeof(pid) - 1, 0);
      ::close(fd_);
      throw InputError(folder.string() + " is in use by another sweep" +
                       (n > 0 ? " (pid " + std::string(pid, static_cast<size_t>(n)) + ")" : std::string()) +
                       "; wait for it or choose another output folder");
    }
    const std::string me = std::to_string(::getpid());
    if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, me.data(), me.size(), 0) < 0) { /* the pid is only informative */ }
  }
  ~SweepLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  SweepLock(const SweepLock&) = delete;
  SweepLock& operator=(const SweepLock&) = delete;

 private:
  int fd_ = -1;
};

// Whether a job finished with these inputs: its .done file holds their fingerprint and its run's summary
// is there.
bool JobFinished(const std::filesystem::path& jobs_dir, const SweepJob& job, const std::string& fingerprint) {
  std::error_code ec;
  const auto done = jobs_dir / (job.id + ".done");
  if (!std::filesystem::exists(done, ec) || !std::filesystem::exists(jobs_dir / job.id / "summary.json", ec))
    return false;
  try {
    return ReadTextFile(done) == fingerprint + "\n";
  } catch (const InputError&) {
    return false;  // removed between the two checks
  }
}

pid_t Launch(const SweepJob& job, const std::filesystem::path& jobs_dir, int threads) {
  std::vector<std::string> args = {"doe", "run", job.scene.string(), "-o", (jobs_dir / job.id).string(), "--force",
                                   "--threads", std::to_string(threads), "--overlays", "0", "-q"};
  args.insert(args.end(), job.run_arguments.begin(), job.run_arguments.end());
  const std::string log = (jobs_dir / (job.id + ".log")).string();
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw InputError(std::string("cannot start a job: fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    // A job outlives a sweep killed outright only to race the rerun for its folder: it gets SIGINT
    // (its own clean stop) when the sweep dies; if the sweep died before this line, stop now.
    ::prctl(PR_SET_PDEATHSIG, SIGINT);
    if (::getppid() != parent) ::_exit(130);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv("/proc/self/exe", argv.data());
    std::fprintf(stderr, "doe sweep: cannot execute /proc/self/exe: %s\n", std::strerror(errno));
    ::_exit(127);
  }
  return pid;
}

struct Stat {
  std::vector<double> values;
  double Mean() const {
    double s = 0;
    for (double v : values) s += v;
    return values.empty() ? NAN : s / static_cast<double>(values.size());
  }
  // Sample standard deviation across seeds (n - 1); 0 for a single seed.
  double Std() const {
    if (values.size() < 2) return values.empty() ? NAN : 0.0;
    const double m = Mean();
    double s = 0;
    for (double v : values) s += (v - m) * (v - m);
    return std::sqrt(s / static_cast<double>(values.size() - 1));
  }
};

// The metrics a sweep aggregates, and their values for one variant's run (NaN where undefined). The
// dynamic share (core/dynamic_share.h) is the run's dataset's, the same for every variant of a job:
// its per-frame statistics (shares in [0, 1], frame counts) averaged over the seeds like the others.
const char* kMetrics[] = {"ate_rmse", "rpe_translation_rmse", "rpe_rotation_deg_rmse", "precision", "recall",
                          "f1", "static_kept", "static_in_box_kept", "tracked_fraction",
                          "keypoint_share_mean", "keypoint_share_p90", "keypoint_share_max",
                          "keypoint_frames_at_least_30", "keypoint_share_frames",
                          "pixel_share_mean", "pixel_share_p90", "pixel_share_max", "pixel_frames_at_least_30"};

std::vector<double> SweepValues(const slam::VariantMetrics& m) {
  const auto rmse = [&](const std::optional<ErrorStats> slam::TrackingMetrics::*stats) {
    return m.tracking && (*m.tracking.*stats) ? (*m.tracking.*stats)->rmse : NAN;
  };
  const filter::Evaluation e = m.filter && m.filter->evaluation ? *m.filter->evaluation : filter::Evaluation{};
  std::vector<double> values = {rmse(&slam::TrackingMetrics::ate), rmse(&slam::TrackingMetrics::rpe_translation),
                                rmse(&slam::TrackingMetrics::rpe_rotation_deg), e.moving.Precision(), e.moving.Recall(),
                                e.moving.F1(), e.StaticKept(), e.StaticInBoxKept(),
                                m.tracking ? static_cast<double>(m.tracking->tracked()) / std::max(1, m.frames) : NAN};
  // Unset (no ground truth, or no keypoints) and statistics over no frame stay NaN: left out.
  const auto share = [&](const std::optional<ShareStats>& s, bool with_frames) {
    const bool have = s && s->frames > 0;
    values.insert(values.end(), {have ? s->mean : NAN, have ? s->p90 : NAN, have ? s->max : NAN,
                                 have ? static_cast<double>(s->frames_at_least_30) : NAN});
    if (with_frames) values.push_back(have ? static_cast<double>(s->frames) : NAN);
  };
  const std::optional<DynamicShare>& d = m.dynamic_share;
  share(d ? d->keypoints : std::nullopt, true);
  share(d ? std::optional<ShareStats>(d->pixels) : std::nullopt, false);
  return values;
}

std::string Cell(const Stat& s, int decimals) {
  if (s.values.empty() || !std::isfinite(s.Mean())) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f ± %.*f", decimals, s.Mean(), decimals, s.Std());
  return buf;
}

void Aggregate(const SweepManifest& manifest, const std::vector<SweepJob>& jobs, const std::filesystem::path& out) {
  // (scene, override, variant) -> metric -> values over seeds, in manifest order.
  using Key = std::tuple<std::string, std::string, std::string>;
  std::map<Key, std::map<std::string, Stat>> table;
  std::vector<Key> order;
  for (const SweepJob& job : jobs) {
    const std::map<std::string, slam::VariantMetrics> variants = ReadRunSummary(out / "jobs" / job.id / "summary.json");
    for (const std::string& v : manifest.variants) {
      const Key key{job.scene_name, job.override_set.name, v};
      if (!table.count(key)) order.push_back(key);
      const auto m = variants.find(v);
      if (m == variants.end())
        throw InputError((out / "jobs" / job.id / "summary.json").string() + ": no results of variant '" + v + "'");
      const std::vector<double> values = SweepValues(m->second);
      for (size_t i = 0; i < values.size(); ++i)
        if (std::isfinite(values[i])) table[key][kMetrics[i]].values.push_back(values[i]);
    }
  }
  // Tables per option set, scenes and variants in manifest order within each.
  auto rank = [&](const Key& k) {
    size_t o = 0, sc = 0, v = 0;
    for (size_t i = 0; i < manifest.overrides.size(); ++i) o = manifest.overrides[i].name == std::get<1>(k) ? i : o;
    for (size_t i = 0; i < jobs.size(); ++i)
      if (jobs[i].scene_name == std::get<0>(k)) {
        sc = i;
        break;
      }
    for (size_t i = 0; i < manifest.variants.size(); ++i) v = manifest.variants[i] == std::get<2>(k) ? i : v;
    return std::make_tuple(o, sc, v);
  };
  std::stable_sort(order.begin(), order.end(), [&](const Key& a, const Key& b) { return rank(a) < rank(b); });
  std::ostringstream csv, md;
  nlohmann::json rows = nlohmann::json::array();
  csv << "scene,override,variant,seeds";
  for (const char* metric : kMetrics) csv << "," << metric << "_mean," << metric << "_std";
  csv << "\n";
  md << "# doe sweep: " << manifest.file.string() << "\n\n" << jobs.size() << " jobs; mean ± standard deviation (n-1) over seeds ";
  for (size_t i = 0; i < manifest.seeds.size(); ++i) md << (i ? ", " : "") << manifest.seeds[i];
  md << ". ATE RMSE after se3 alignment, RPE per 1 s; precision and recall of the removal of moving features.\n";
  std::string last_override;
  for (const Key& key : order) {
    const auto& [scene, override_name, variant] = key;
    auto& stats = table[key];
    nlohmann::json row = {{"scene", scene}, {"override", override_name}, {"variant", variant},
                          {"seeds", manifest.seeds.size()}};
    for (const char* metric : kMetrics) {
      const Stat& s = stats[metric];
      row[metric] = s.values.empty() ? nlohmann::json(nullptr) : nlohmann::json{{"mean", s.Mean()}, {"std", s.Std()}, {"n", s.values.size()}};
    }
    rows.push_back(row);
    csv << scene << "," << override_name << "," << variant << "," << manifest.seeds.size();
    for (const char* metric : kMetrics) {
      const Stat& s = stats[metric];
      char buf[64];
      if (s.values.empty()) csv << ",,";
      else std::snprintf(buf, sizeof(buf), ",%.6g,%.6g", s.Mean(), s.Std()), csv << buf;
    }
    csv << "\n";
    if (override_name != last_override) {
      md << "\n## " << override_name << "\n\n| scene | variant | ATE RMSE (m) | RPE trans. (m/s) | precision | recall | F1 | "
            "static kept | static in boxes kept | tracked |\n|---|---|---|---|---|---|---|---|---|---|\n";
      last_override = override_name;
    }
    md << "| " << scene << " | " << variant << " | " << Cell(stats["ate_rmse"], 4) << " | "
       << Cell(stats["rpe_translation_rmse"], 4) << " | " << Cell(stats["precision"], 3) << " | "
       << Cell(stats["recall"], 3) << " | " << Cell(stats["f1"], 3) << " | " << Cell(stats["static_kept"], 3) << " | "
       << Cell(stats["static_in_box_kept"], 3) << " | " << Cell(stats["tracked_fraction"], 3) << " |\n";
  }
  // The dynamic share once per scene and option set (it is the dataset's: the first variant's rows).
  bool share_heading = false;
  for (const Key& key : order) {
    auto& stats = table[key];
    if (std::get<2>(key) != manifest.variants.front() || stats["pixel_share_mean"].values.empty()) continue;
    if (!share_heading) {
      md << "\n## dynamic share\n\nPer frame, the keypoints on moving pixels (of the frames with keypoints) and the "
            "moving pixels; mean over seeds of each run's mean, 90th percentile (linear interpolation), maximum "
            "and frames at or above 30 %.\n\n| scene | option set | keypoints mean | keypoints p90 | keypoints max "
            "| frames >= 30 % | pixels mean | pixels p90 | pixels max | pixel frames >= 30 % |\n"
            "|---|---|---|---|---|---|---|---|---|---|\n";
      share_heading = true;
    }
    const Stat &high = stats["keypoint_frames_at_least_30"], &frames = stats["keypoint_share_frames"];
    const auto percent = [&](const char* metric) { return SharePercent(stats[metric].Mean()); };
    md << "| " << std::get<0>(key) << " | " << std::get<1>(key) << " | " << percent("keypoint_share_mean") << " | "
       << percent("keypoint_share_p90") << " | " << percent("keypoint_share_max") << " | "
       << (high.values.empty() ? "-" : Fixed(high.Mean(), 1) + " / " + Fixed(frames.Mean(), 0)) << " | "
       << percent("pixel_share_mean") << " | " << percent("pixel_share_p90") << " | " << percent("pixel_share_max")
       << " | " << Fixed(stats["pixel_frames_at_least_30"].Mean(), 1) << " |\n";
  }
  WriteTextFileAtomic(out / "sweep.json", rows.dump(2) + "\n");
  WriteTextFileAtomic(out / "sweep.csv", csv.str());
  WriteTextFileAtomic(out / "sweep.md", md.str());
}

// The jobs of a sweep folder and the fingerprints of their inputs.
struct SweepPlan {
  SweepManifest manifest;
  std::vector<SweepJob> jobs;
  std::vector<std::string> fingerprints;  // per job
};

SweepPlan Plan(const std::filesystem::path& manifest_path) {
  SweepPlan plan;
  plan.manifest = ReadSweepManifest(manifest_path);
  plan.jobs = SweepJobs(plan.manifest);
  for (const SweepJob& job : plan.jobs) plan.fingerprints.push_back(Fingerprint(JobInputs(job)));
  return plan;
}

// Leftovers of killed runs (hidden partial folders, doe run's own) and tables of an older sweep.
void RemoveLeftovers(const std::filesystem::path& out) {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(out / "jobs"))
    if (e.path().filename().string().find(".partial-") != std::string::npos) std::filesystem::remove_all(e.path(), ec);
  std::filesystem::remove(out / "sweep.csv", ec);
  std::filesystem::remove(out / "sweep.md", ec);
  std::filesystem::remove(out / "sweep.json", ec);
}

int PrintTables(const SweepPlan& plan, const std::filesystem::path& out, bool json) {
  Aggregate(plan.manifest, plan.jobs, out);
  if (json) {
    std::printf("%s", ReadTextFile(out / "sweep.json").c_str());
    return 0;
  }
  std::printf("%s\n", ReadTextFile(out / "sweep.md").c_str());
  std::printf("tables: %s/sweep.md, %s/sweep.csv; runs: %s/\n", out.c_str(), out.c_str(), (out / "jobs").c_str());
  return 0;
}

std::string JoinIds(const std::vector<std::string>& ids, const char* separator = " ") {
  std::string s;
  for (const std::string& id : ids) s += (s.empty() ? "" : separator) + id;
  return s;
}

// The refusal to start a sweep into a folder whose earlier Slurm arrays still have tasks queued or running.
InputError StillActive(const std::filesystem::path& out, const std::vector<std::string>& active) {
  return InputError(out.string() + ": Slurm array " + JoinIds(active, ", ") +
                    " of an earlier sweep still has tasks queued or running; wait for it (doe sweep --collect " +
                    out.string() + ") or cancel it (scancel " + JoinIds(active) + ")");
}

// Local engine: `workers` processes at a time. Returns the ids of the jobs that failed.
std::vector<std::string> RunLocal(const SweepPlan& plan, const std::vector<size_t>& pending, const std::filesystem::path& jobs_dir,
                                  int workers, int threads, int total_done_before, bool quiet) {
  const std::vector<SweepJob>& jobs = plan.jobs;
  std::map<pid_t, size_t> running;
  std::vector<std::string> failed;
  size_t next = 0;
  int finished = 0;
  bool forwarded = false;
  Progress progress("sweep", static_cast<long>(pending.size()), quiet);
  while (next < pending.size() || !running.empty()) {
    while (g_sweep_signal.load() == 0 && next < pending.size() && static_cast<int>(running.size()) < workers) {
      const size_t i = pending[next++];
      running[Launch(jobs[i], jobs_dir, threads)] = i;
    }
    // Pass an interruption on to the running jobs once (they remove their partial folders and exit 2).
    if (const int sig = g_sweep_signal.load(); sig != 0 && !forwarded) {
      for (const auto& [child, index] : running) ::kill(child, sig);
      forwarded = true;
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      break;
    }
    auto it = running.find(pid);
    if (it == running.end()) continue;
    const size_t i = it->second;
    running.erase(it);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      WriteTextFileAtomic(jobs_dir / (jobs[i].id + ".done"), plan.fingerprints[i] + "\n");
      progress.Update(++finished);
    } else if (g_sweep_signal.load() == 0) {
      failed.push_back(jobs[i].id);
    }
  }
  progress.Finish("");
  if (g_sweep_signal.load() != 0)
    throw InputError("sweep interrupted: " + std::to_string(finished + total_done_before) + " of " +
                     std::to_string(jobs.size()) + " jobs finished; run the same command again to resume");
  return failed;
}

// A failure report: each job with the scheduler's state where it has one and the tail of its logs.
std::string SlurmFailureReport(const SlurmEngine& slurm, const std::vector<std::string>& failed,
                               const std::map<std::string, SlurmTaskState>& states) {
  std::string report;
  for (const std::string& id : failed) {
    const auto it = states.find(id);
    const SlurmTaskState* state = it == states.end() ? nullptr : &it->second;
    report += "\n  " + id + ": " +
              (state ? state->state + " (array task " + state->array + "_" + state->task + ", exit code " +
                           state->exit_code + ")"
                     : std::string("no record in Slurm (a task cancelled before it started leaves none; finished "
                                   "ones are kept for MinJobAge, 300 s by default)")) +
              "\n" + slurm.LogTail(id, state);
  }
  return report;
}

SlurmOptions MakeSlurmOptions(const SweepFlags& flags, const std::filesystem::path& out) {
  SlurmOptions o;
  o.out = std::filesystem::absolute(out).lexically_normal();
  std::error_code ec;
  o.doe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw InputError(std::string("cannot find the doe binary (/proc/self/exe): ") + ec.message());
  o.threads = flags.threads;
  o.slurm_args = flags.slurm_args;
  o.quiet = flags.quiet;
  return o;
}

// Slurm engine: the pending jobs as job arrays, waited for (or only submitted), failed tasks
// resubmitted up to `retries` times. Returns the ids of the jobs that failed, with `report` filled.
std::vector<std::string> RunSlurm(SlurmEngine& slurm, const SweepPlan& plan, std::vector<size_t> pending,
                                  const std::filesystem::path& out, const SweepFlags& flags, bool& submitted_only,
                                  std::string& report) {
  const std::filesystem::path jobs_dir = out / "jobs";
  std::map<std::string, size_t> index;
  for (size_t i = 0; i < plan.jobs.size(); ++i) index[plan.jobs[i].id] = i;
  const auto is_done = [&](const std::string& id) {
    const size_t i = index.at(id);
    return JobFinished(jobs_dir, plan.jobs[i], plan.fingerprints[i]);
  };
  std::vector<std::string> failed;
  for (int attempt = 0; attempt <= flags.retries && !pending.empty(); ++attempt) {
    std::vector<SlurmTask> tasks;
    for (size_t i : pending) tasks.push_back({&plan.jobs[i], plan.fingerprints[i]});
    const std::vector<std::string> arrays = slurm.Submit(tasks);
    if (!flags.quiet)
      std::fprintf(stderr, "doe sweep: submitted %zu jobs as Slurm array %s (%d CPU%s per task)%s\n", tasks.size(),
                   JoinIds(arrays, ", ").c_str(), flags.threads, flags.threads == 1 ? "" : "s",
                   attempt > 0 ? (", retry " + std::to_string(attempt) + " of " + std::to_string(flags.retries)).c_str() : "");
    if (flags.submit_only) {
      submitted_only = true;
      std::printf("submitted array %s (%zu tasks); `doe sweep --collect %s` writes the tables once they have "
                  "finished; `squeue -j %s` shows them\n",
                  JoinIds(arrays, ", ").c_str(), tasks.size(), out.c_str(), JoinIds(arrays, ",").c_str());
      return {};
    }
    if (!slurm.Wait(arrays, tasks, is_done, g_sweep_signal))
      throw InputError("sweep interrupted: its Slurm array " + JoinIds(arrays, ", ") +
                       " was cancelled; run the same command again to resume");
    std::map<std::string, SlurmTaskState> states = slurm.FinalStates(arrays);
    // A task that completed with exit code 0 writes its .done file; on a network filesystem it may show
    // on this node a little later.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    failed.clear();
    std::vector<size_t> again;
    for (size_t i : pending) {
      const std::string& id = plan.jobs[i].id;
      const auto st = states.find(id);
      const bool completed = st != states.end() && st->second.state == "COMPLETED" && st->second.exit_code == "0:0";
      while (!is_done(id) && completed && std::chrono::steady_clock::now() < deadline && g_sweep_signal.load() == 0)
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
      if (is_done(id)) continue;
      failed.push_back(id);
      again.push_back(i);
    }
    if (!failed.empty()) {
      report = SlurmFailureReport(slurm, failed, states);
      for (const std::string& id : failed) {
        const auto st = states.find(id);
        if (st != states.end() && st->second.state == "COMPLETED" && st->second.exit_code == "0:0")
          report += "    (COMPLETED, but its .done file did not appear within 30 s: is " + out.string() +
                    " on a filesystem every node shares?)\n";
      }
      if (attempt < flags.retries && !flags.quiet)
        std::fprintf(stderr, "doe sweep: %zu jobs failed:%s  resubmitting them\n", failed.size(), report.c_str());
    }
    pending = again;
  }
  return failed;
}

int CollectSweep(const SweepFlags& flags) {
  const std::filesystem::path out = flags.collect;
  const auto record = out / "slurm" / "manifest.txt";
  std::error_code ec;
  if (!std::filesystem::exists(record, ec))
    throw InputError(out.string() + " holds no sweep submitted with --engine slurm (no " + record.string() + ")");
  const SweepLock lock(out);
  const SweepPlan plan = Plan(TrimEnd(ReadTextFile(record)));
  SlurmEngine slurm(MakeSlurmOptions(flags, out));
  const std::filesystem::path jobs_dir = out / "jobs";
  std::vector<std::string> not_done;
  for (size_t i = 0; i < plan.jobs.size(); ++i)
    if (!JobFinished(jobs_dir, plan.jobs[i], plan.fingerprints[i])) not_done.push_back(plan.jobs[i].id);
  if (const std::vector<std::string> active = slurm.ActiveArrays(); !active.empty()) {
    std::fprintf(stderr,
                 "doe sweep: %zu of %zu jobs finished; Slurm array %s still has tasks queued or running: run "
                 "--collect again later (no tables written)\n",
                 plan.jobs.size() - not_done.size(), plan.jobs.size(), JoinIds(active, ", ").c_str());
    return 3;
  }
  if (!not_done.empty()) {
    std::vector<std::string> arrays;
    for (const auto& [key, id] : slurm.TaskTable())
      if (std::find(arrays.begin(), arrays.end(), key.first) == arrays.end()) arrays.push_back(key.first);
    throw InputError(std::to_string(not_done.size()) + " of " + std::to_string(plan.jobs.size()) +
                     " jobs did not finish (no tables written); run the sweep command again to resubmit them:" +
                     SlurmFailureReport(slurm, not_done, slurm.FinalStates(arrays)));
  }
  RemoveLeftovers(out);
  return PrintTables(plan, out, flags.json);
}

int RunSweep(const SweepFlags& flags) {
  if (!flags.collect.empty()) {
    if (!flags.manifest.empty() || !flags.output.empty())
      throw InputError("--collect OUT reads the sweep's own record of its manifest: give no MANIFEST or -o with it");
    if (flags.submit_only) throw InputError("--collect and --submit-only exclude each other");
    return CollectSweep(flags);
  }
  if (flags.manifest.empty() || flags.output.empty())
    throw InputError("doe sweep needs MANIFEST and -o OUT (or --collect OUT)");
  const bool slurm_engine = flags.engine == "slurm";
  if (!slurm_engine && (flags.submit_only || !flags.slurm_args.empty() || flags.retries > 0))
    throw InputError("--submit-only, --slurm-args and --retries need --engine slurm");
  const SweepPlan plan = Plan(flags.manifest);
  const std::vector<SweepJob>& jobs = plan.jobs;
  const SweepManifest& manifest = plan.manifest;
  const int workers = flags.workers > 0     ? flags.workers
                      : manifest.workers > 0 ? manifest.workers
                                             : static_cast<int>(tbb::info::default_concurrency());
  const std::filesystem::path out = flags.output;
  const std::filesystem::path jobs_dir = out / "jobs";
  std::error_code ec;
  std::filesystem::create_directories(jobs_dir, ec);
  if (ec) throw InputError(jobs_dir.string() + ": cannot create: " + ec.message());
  const SweepLock lock(out);

  struct sigaction action {};
  action.sa_handler = OnSweepSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  // Arrays of an earlier Slurm sweep into this folder that are still queued or running: the Slurm
  // engine waits for them (a rerun after the waiting process was killed), the local one refuses.
  std::optional<SlurmEngine> slurm;
  if (slurm_engine) {
    slurm.emplace(MakeSlurmOptions(flags, out));
  } else if (std::filesystem::exists(out / "slurm" / "arrays.tsv", ec)) {
    std::vector<std::string> active;
    try {
      SlurmOptions probe = MakeSlurmOptions(flags, out);
      probe.squeue_attempts = 1;
      active = SlurmEngine(probe).ActiveArrays();
    } catch (const InputError& e) {
      // No Slurm tools or no controller here: nothing can tell whether that sweep's arrays run.
      if (!flags.quiet)
        std::fprintf(stderr, "doe sweep: warning: %s holds an earlier Slurm sweep, and Slurm cannot be asked whether "
                             "its arrays still run: %s\n", out.c_str(), e.what());
    }
    if (!active.empty())
      throw StillActive(out, active);
  }
  if (slurm) {
    WriteTextFileAtomic(out / "slurm" / "manifest.txt",
                        std::filesystem::absolute(flags.manifest).lexically_normal().string() + "\n");
    if (const std::vector<std::string> active = slurm->ActiveArrays(); !active.empty()) {
      if (flags.submit_only)
        throw StillActive(out, active);
      if (!flags.quiet)
        std::fprintf(stderr, "doe sweep: waiting for Slurm array %s, submitted earlier into %s\n",
                     JoinIds(active, ", ").c_str(), out.c_str());
      std::vector<SlurmTask> earlier;
      const auto table = slurm->TaskTable();
      for (size_t i = 0; i < jobs.size(); ++i)
        for (const auto& [key, id] : table)
          if (id == jobs[i].id && std::find(active.begin(), active.end(), key.first) != active.end()) {
            earlier.push_back({&jobs[i], plan.fingerprints[i]});
            break;
          }
      const auto is_done = [&](const std::string& id) {
        for (size_t i = 0; i < jobs.size(); ++i)
          if (jobs[i].id == id) return JobFinished(jobs_dir, jobs[i], plan.fingerprints[i]);
        return false;
      };
      if (!slurm->Wait(active, earlier, is_done, g_sweep_signal))
        throw InputError("sweep interrupted: Slurm array " + JoinIds(active, ", ") +
                         " was cancelled; run the same command again to resume");
    }
  }
  RemoveLeftovers(out);

  std::vector<size_t> pending;
  int skipped = 0;
  for (size_t i = 0; i < jobs.size(); ++i) {
    if (JobFinished(jobs_dir, jobs[i], plan.fingerprints[i])) {
      ++skipped;
    } else {
      std::filesystem::remove(jobs_dir / (jobs[i].id + ".done"), ec);
      pending.push_back(i);
    }
  }
  if (!flags.quiet)
    std::fprintf(stderr, "doe sweep: %zu jobs (%zu scenes x %zu option sets x %zu seeds, %zu variants each): %d already "
                 "finished, %zu to run %s\n",
                 jobs.size(), manifest.scenes.size(), manifest.overrides.size(), manifest.seeds.size(),
                 manifest.variants.size(), skipped, pending.size(),
                 slurm ? "on Slurm" : ("on " + std::to_string(workers) + " workers").c_str());

  std::vector<std::string> failed;
  std::string report;
  if (slurm) {
    bool submitted_only = false;
    failed = RunSlurm(*slurm, plan, pending, out, flags, submitted_only, report);
    if (submitted_only) return 0;
  } else {
    failed = RunLocal(plan, pending, jobs_dir, workers, flags.threads, skipped, flags.quiet);
    for (const std::string& id : failed) report += "\n  " + (jobs_dir / (id + ".log")).string();
  }
  if (flags.submit_only) {  // nothing was left to submit
    std::printf("nothing to submit: all %zu jobs finished; `doe sweep --collect %s` writes the tables\n", jobs.size(),
                out.c_str());
    return 0;
  }
  if (!failed.empty())
    throw InputError(std::to_string(failed.size()) + " of " + std::to_string(jobs.size()) +
                     " jobs failed (no tables written; the others are kept for a rerun); see" + report);
  return PrintTables(plan, out, flags.json);
}

}  // namespace

Command AddSweepCommand(CLI::App& root) {
  auto flags = std::make_shared<SweepFlags>();
  CLI::App* app = root.add_subcommand(
      "sweep",
      "Run a sweep manifest (scenes x seeds x option sets; each job one `doe run` of the manifest's\n"
      "variants) on N local workers or as a Slurm job array, resumably, and aggregate OUT/sweep.csv and\n"
      "OUT/sweep.md (mean and spread across seeds). See tools/doe/sweep_manifest.h or the README for the\n"
      "manifest format. Exit codes: 0 done, 2 bad input or failed jobs, 3 (--collect) jobs still running.");
  app->add_option("MANIFEST", flags->manifest, "sweep manifest (YAML)");
  app->add_option("-o,--output", flags->output, "sweep folder (created, or resumed if it exists)");
  app->add_option("--workers", flags->workers, "parallel jobs of the local engine (default: the manifest's, else all cores)")
      ->check(CLI::Range(1, 256));
  app->add_option("--threads", flags->threads, "threads per job (doe run --threads; with Slurm also --cpus-per-task)")
      ->check(CLI::Range(1, 256));
  app->add_option("--engine", flags->engine, "local (a process pool on this machine) or slurm (a job array)")
      ->check(CLI::IsMember({"local", "slurm"}));
  app->add_option("--slurm-args", flags->slurm_args,
                  "extra sbatch arguments, split as a shell would (e.g. \"--partition=cpu --time=02:00:00 "
                  "--account=lab\")");
  app->add_option("--retries", flags->retries, "resubmit failed Slurm tasks up to N times")->check(CLI::Range(0, 100));
  app->add_flag("--submit-only", flags->submit_only,
                "submit the Slurm array and exit; --collect OUT writes the tables later");
  app->add_option("--collect", flags->collect,
                  "write the tables of a Slurm sweep submitted into OUT (exit 3 while its tasks still run)");
  app->add_flag("-q,--quiet", flags->quiet, "no progress on stderr");
  app->add_flag("--json", flags->json, "print sweep.json (the aggregated rows) instead of the table");
  return {app, [flags] { return RunSweep(*flags); }};
}

}  // namespace doe::cli
