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
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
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

namespace doe::cli {

namespace {

std::atomic<int> g_sweep_signal{0};
extern "C" void OnSweepSignal(int sig) { g_sweep_signal.store(sig); }

struct SweepFlags {
  std::string manifest, output;
  int workers = 0;
  bool quiet = false, json = false;
};

// FNV-1a, 64 bit, as hex: the fingerprint of a job's inputs.
std::string Fingerprint(const std::string& text) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  char buf[20];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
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

pid_t Launch(const SweepJob& job, const std::filesystem::path& jobs_dir) {
  std::vector<std::string> args = {"doe", "run", job.scene.string(), "-o", (jobs_dir / job.id).string(), "--force",
                                   "--threads", "1", "--overlays", "0", "-q"};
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

int RunSweep(const SweepFlags& flags) {
  const SweepManifest manifest = ReadSweepManifest(flags.manifest);
  const std::vector<SweepJob> jobs = SweepJobs(manifest);
  const int workers = flags.workers > 0     ? flags.workers
                      : manifest.workers > 0 ? manifest.workers
                                             : static_cast<int>(tbb::info::default_concurrency());
  const std::filesystem::path out = flags.output;
  const std::filesystem::path jobs_dir = out / "jobs";
  std::error_code ec;
  std::filesystem::create_directories(jobs_dir, ec);
  if (ec) throw InputError(jobs_dir.string() + ": cannot create: " + ec.message());
  const SweepLock lock(out);
  // Leftovers of killed runs: hidden partial folders (doe run's own), and tables of an older sweep.
  for (const auto& e : std::filesystem::directory_iterator(jobs_dir))
    if (e.path().filename().string().find(".partial-") != std::string::npos) std::filesystem::remove_all(e.path(), ec);
  std::filesystem::remove(out / "sweep.csv", ec);
  std::filesystem::remove(out / "sweep.md", ec);
  std::filesystem::remove(out / "sweep.json", ec);

  std::vector<size_t> pending;
  std::map<size_t, std::string> fingerprints;
  int skipped = 0;
  for (size_t i = 0; i < jobs.size(); ++i) {
    fingerprints[i] = Fingerprint(JobInputs(jobs[i]));
    const auto done = jobs_dir / (jobs[i].id + ".done");
    const bool finished = std::filesystem::exists(done, ec) &&
                          std::filesystem::exists(jobs_dir / jobs[i].id / "summary.json", ec) &&
                          ReadTextFile(done) == fingerprints[i] + "\n";
    if (finished) {
      ++skipped;
    } else {
      std::filesystem::remove(done, ec);
      pending.push_back(i);
    }
  }
  if (!flags.quiet)
    std::fprintf(stderr, "doe sweep: %zu jobs (%zu scenes x %zu option sets x %zu seeds, %zu variants each): %d already "
                 "finished, %zu to run on %d workers\n",
                 jobs.size(), manifest.scenes.size(), manifest.overrides.size(), manifest.seeds.size(),
                 manifest.variants.size(), skipped, pending.size(), workers);

  struct sigaction action {};
  action.sa_handler = OnSweepSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  std::map<pid_t, size_t> running;
  std::vector<std::string> failed;
  size_t next = 0;
  int finished = 0;
  bool forwarded = false;
  Progress progress("sweep", static_cast<long>(pending.size()), flags.quiet);
  while (next < pending.size() || !running.empty()) {
    while (g_sweep_signal.load() == 0 && next < pending.size() && static_cast<int>(running.size()) < workers) {
      const size_t i = pending[next++];
      running[Launch(jobs[i], jobs_dir)] = i;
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
      WriteTextFileAtomic(jobs_dir / (jobs[i].id + ".done"), fingerprints[i] + "\n");
      progress.Update(++finished);
    } else if (g_sweep_signal.load() == 0) {
      failed.push_back(jobs[i].id);
    }
  }
  progress.Finish("");
  if (g_sweep_signal.load() != 0)
    throw InputError("sweep interrupted: " + std::to_string(finished + skipped) + " of " + std::to_string(jobs.size()) +
                     " jobs finished; run the same command again to resume");
  if (!failed.empty()) {
    std::string list;
    for (const std::string& id : failed) list += "\n  " + (jobs_dir / (id + ".log")).string();
    throw InputError(std::to_string(failed.size()) + " of " + std::to_string(jobs.size()) +
                     " jobs failed (no tables written; the others are kept for a rerun); see" + list);
  }
  Aggregate(manifest, jobs, out);
  if (flags.json) {
    std::printf("%s", ReadTextFile(out / "sweep.json").c_str());
    return 0;
  }
  std::printf("%s\n", ReadTextFile(out / "sweep.md").c_str());
  std::printf("tables: %s/sweep.md, %s/sweep.csv; runs: %s/\n", out.c_str(), out.c_str(), jobs_dir.c_str());
  return 0;
}

}  // namespace

Command AddSweepCommand(CLI::App& root) {
  auto flags = std::make_shared<SweepFlags>();
  CLI::App* app = root.add_subcommand(
      "sweep",
      "Run a sweep manifest (scenes x seeds x option sets; each job one `doe run` of the manifest's\n"
      "variants) on N local workers, resumably, and aggregate OUT/sweep.csv and OUT/sweep.md (mean and\n"
      "spread across seeds). See tools/doe/sweep_manifest.h or the README for the manifest format.");
  app->add_option("MANIFEST", flags->manifest, "sweep manifest (YAML)")->required();
  app->add_option("-o,--output", flags->output, "sweep folder (created, or resumed if it exists)")->required();
  app->add_option("--workers", flags->workers, "parallel jobs (default: the manifest's, else all cores)")
      ->check(CLI::Range(1, 256));
  app->add_flag("-q,--quiet", flags->quiet, "no progress on stderr");
  app->add_flag("--json", flags->json, "print sweep.json (the aggregated rows) instead of the table");
  return {app, [flags] { return RunSweep(*flags); }};
}

}  // namespace doe::cli
