#include "tools/doe/run_report.h"

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/text.h"
#include "tools/doe/number_format.h"
#include "tools/doe/progress.h"
#include "tools/doe/report_table.h"
#include "tools/doe/svg_plot.h"

namespace doe::cli {

namespace {

const char* VariantColour(filter::Variant v) {
  switch (v) {
    case filter::Variant::kNone: return "#555555";
    case filter::Variant::kSemantic: return "#1f77b4";
    case filter::Variant::kGeometric: return "#2ca02c";
    case filter::Variant::kDoe: return "#d62728";
    case filter::Variant::kOracle: return "#9467bd";
    case filter::Variant::kDoePlus: return "#ff7f0e";
  }
  return "#000000";
}


std::string Percent(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%+.1f %%", v);
  return buf;
}

const slam::VariantResult* Baseline(const RunSummary& run) {
  for (const auto& r : run.results)
    if (r.metrics.variant == filter::Variant::kNone) return &r;
  return nullptr;
}

const char* Name(const slam::VariantResult& r) { return filter::VariantName(r.metrics.variant); }
double AteRmse(const slam::VariantResult& r) {
  const auto& t = r.metrics.tracking;
  return t && t->ate ? t->ate->rmse : NAN;
}
double RpeT(const slam::VariantResult& r) {
  const auto& t = r.metrics.tracking;
  return t && t->rpe_translation ? t->rpe_translation->rmse : NAN;
}
double RpeR(const slam::VariantResult& r) {
  const auto& t = r.metrics.tracking;
  return t && t->rpe_rotation_deg ? t->rpe_rotation_deg->rmse : NAN;
}
long Tracked(const slam::VariantResult& r) { return r.metrics.tracking ? r.metrics.tracking->tracked() : 0; }
// The filter's evaluation; all zero (ratios undefined) for the dense tracker or without ground truth.
filter::Evaluation Scores(const slam::VariantResult& r) {
  return r.metrics.filter && r.metrics.filter->evaluation ? *r.metrics.filter->evaluation : filter::Evaluation{};
}
bool AnyScores(const RunSummary& run) {
  for (const auto& r : run.results)
    if (r.metrics.ground_truth) return true;
  return false;
}
double Removed(const slam::VariantResult& r) { return r.metrics.filter ? static_cast<double>(r.metrics.filter->removed) : 0.0; }

std::string Base64(const std::vector<uint8_t>& data) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((data.size() + 2) / 3 * 4);
  for (size_t i = 0; i < data.size(); i += 3) {
    const uint32_t b = (uint32_t{data[i]} << 16) | (i + 1 < data.size() ? uint32_t{data[i + 1]} << 8 : 0u) |
                       (i + 2 < data.size() ? uint32_t{data[i + 2]} : 0u);
    out += table[(b >> 18) & 63];
    out += table[(b >> 12) & 63];
    out += i + 1 < data.size() ? table[(b >> 6) & 63] : '=';
    out += i + 2 < data.size() ? table[b & 63] : '=';
  }
  return out;
}

std::string Improvement(const slam::VariantResult* none, double (*metric)(const slam::VariantResult&),
                        const slam::VariantResult& r) {
  return none ? Percent(ImprovementPercent(metric(*none), metric(r))) : "-";
}

// The tables of a run - trajectory error and dynamic-feature removal - are tools/doe/report_table.h's,
// as summary.md and report.html both print them.
Table TrajectoryTable(const RunSummary& run) {
  const slam::VariantResult* none = Baseline(run);
  Table t{{"variant", "ATE RMSE (m)", "ATE impr.", "RPE trans. RMSE (m/s)", "RPE impr.", "RPE rot. RMSE (deg/s)",
           "RPE rot. impr.", "frames tracked"},
          {}};
  for (const auto& r : run.results)
    t.rows.push_back({Name(r), Fixed(AteRmse(r), 4), Improvement(none, AteRmse, r), Fixed(RpeT(r), 4),
                      Improvement(none, RpeT, r), Fixed(RpeR(r), 3), Improvement(none, RpeR, r),
                      std::to_string(Tracked(r)) + " / " + std::to_string(r.metrics.frames)});
  return t;
}

Table RemovalTable(const RunSummary& run) {
  Table t{{"variant", "precision", "recall", "F1", "static kept", "static in boxes kept", "removed per frame"}, {}};
  for (const auto& r : run.results) {
    const filter::Evaluation e = Scores(r);
    t.rows.push_back({Name(r), Fixed(e.moving.Precision(), 3), Fixed(e.moving.Recall(), 3), Fixed(e.moving.F1(), 3),
                      Fixed(e.StaticKept(), 3), Fixed(e.StaticInBoxKept(), 3),
                      Fixed(Removed(r) / std::max(1, r.metrics.frames), 1)});
  }
  return t;
}

// The dataset's dynamic share, the same for every variant of a run: the first variant's that has one.
const DynamicShare* RunDynamicShare(const RunSummary& run) {
  for (const auto& r : run.results)
    if (r.metrics.dynamic_share) return &*r.metrics.dynamic_share;
  return nullptr;
}

// The console's short form: "dynamic share: keypoints on moving pixels mean 5.2 %, p90 11.0 %, max
// 24.1 %, 0 of 443 frames >= 30 %; moving pixels mean 3.0 %, max 12.1 %".
std::string DynamicShareLine(const DynamicShare& d) {
  std::string line = "dynamic share: ";
  if (const auto& k = d.keypoints)
    line += "keypoints on moving pixels mean " + SharePercent(k->mean) + ", p90 " + SharePercent(k->p90) + ", max " +
            SharePercent(k->max) + ", " + std::to_string(k->frames_at_least_30) + " of " + std::to_string(k->frames) +
            " frames >= 30 %; ";
  return line + "moving pixels mean " + SharePercent(d.pixels.mean) + ", max " + SharePercent(d.pixels.max);
}

Table DynamicShareTable(const DynamicShare& d) {
  Table t{{"share per frame", "mean", "median", "p90", "max", "frames >= 30 %"}, {}};
  const auto row = [&](const std::string& name, const ShareStats& s) {
    t.rows.push_back({name, SharePercent(s.mean), SharePercent(s.median), SharePercent(s.p90), SharePercent(s.max),
                      std::to_string(s.frames_at_least_30) + " / " + std::to_string(s.frames)});
  };
  row("moving pixels", d.pixels);
  if (d.keypoints) row("keypoints on moving pixels", *d.keypoints);
  return t;
}

}  // namespace

double ImprovementPercent(double baseline, double value) {
  if (!std::isfinite(baseline) || !std::isfinite(value) || baseline <= 0) return NAN;
  return 100.0 * (baseline - value) / baseline;
}

nlohmann::json SummaryJson(const RunSummary& run) {
  nlohmann::json j = {{"source", run.source},
                      {"dataset", run.dataset_kept ? nlohmann::json(run.dataset.string()) : nlohmann::json(nullptr)},
                      {"rendered", run.rendered},
                      {"seconds", run.seconds},
                      {"render_seconds", run.render_seconds},
                      {"track_seconds", run.track_seconds},
                      {"variants", nlohmann::json::object()}};
  const slam::VariantResult* none = Baseline(run);
  for (const auto& r : run.results) {
    nlohmann::json m = slam::MetricsJson(r.metrics);
    m["results"] = (run.output / Name(r)).string();
    if (none && std::isfinite(AteRmse(r)) && std::isfinite(AteRmse(*none))) {
      m["ate_improvement_percent"] = ImprovementPercent(AteRmse(*none), AteRmse(r));
      m["rpe_translation_improvement_percent"] = ImprovementPercent(RpeT(*none), RpeT(r));
      m["rpe_rotation_improvement_percent"] = ImprovementPercent(RpeR(*none), RpeR(r));
    }
    j["variants"][Name(r)] = m;
  }
  if (!run.results.empty()) j["frames"] = run.results.front().metrics.frames;
  if (const DynamicShare* d = RunDynamicShare(run)) j["dynamic_share"] = DynamicShareJson(*d);
  return j;
}

std::string SummaryMarkdown(const RunSummary& run) {
  std::ostringstream o;
  o << "## " << run.source << " (" << (run.results.empty() ? 0 : run.results.front().metrics.frames) << " frames)\n\n";
  if (const DynamicShare* d = RunDynamicShare(run))
    o << "Dynamic share of the dataset (per frame; p90: 90th percentile, linear interpolation; keypoints: "
         "frames with keypoints):\n\n"
      << Markdown(DynamicShareTable(*d)) << "\n";
  o << "Trajectory error (ATE: se3 alignment; RPE: per 1 s), improvement over `none` in per cent:\n\n"
    << Markdown(TrajectoryTable(run));
  if (AnyScores(run))
    o << "\nDynamic-feature removal against the ground-truth moving mask (all frames, all keypoints):\n\n"
      << Markdown(RemovalTable(run));
  o << "\nms per frame (one pass: images, ORB and matching shared by the variants): ";
  if (!run.results.empty()) {
    const slam::StageTimings& f = run.results.front().metrics.ms_per_frame;
    o << "ORB " << Fixed(f.orb, 1) << ", matching " << Fixed(f.match, 1);
    for (const auto& r : run.results)
      o << "; " << Name(r) << " filter " << Fixed(r.metrics.ms_per_frame.filter, 2) << " + track "
        << Fixed(r.metrics.ms_per_frame.track, 1);
  }
  o << ".\n";
  return o.str();
}

namespace {

void HtmlHead(std::ostream& h, const RunSummary& run) {
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>doe run: " << XmlEscape(run.source)
    << "</title>\n<style>body{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}"
       "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}"
       "th{background:#f4f4f4}td:first-child{text-align:left}figure{display:inline-block;margin:4px}"
       "figcaption{font-size:12px;color:#555}img{max-width:480px}"
       ".side-by-side{display:flex;gap:12px}.side-by-side>div{flex:1;min-width:0}.side-by-side svg{width:100%;height:auto}"
       "</style></head><body>\n";
  h << "<h1>doe run: " << XmlEscape(run.source) << "</h1>\n<p>";
  if (run.dataset_kept) h << "Dataset <code>" << XmlEscape(run.dataset.string()) << "</code>";
  else h << "Dataset not kept (<code>--no-dataset</code>; <code>doe render</code> writes it)";
  if (run.rendered)
    h << ", rendered by this run in the same pass as the variants ran: " << Fixed(run.seconds, 1)
      << " s in all, of which " << Fixed(run.render_seconds, 1) << " s in the renderer.</p>\n";
  else
    h << "; filter and tracking of all variants " << Fixed(run.track_seconds, 1) << " s.</p>\n";
}

// The tables (the same content as summary.md).
void HtmlTables(std::ostream& h, const RunSummary& run) {
  if (const DynamicShare* d = RunDynamicShare(run))
    h << "<h2 id=\"dynamic-share\">Dynamic share of the dataset</h2>\n" << Html(DynamicShareTable(*d), "table-dynamic-share");
  h << "<h2 id=\"trajectory-error\">Trajectory error</h2>\n" << Html(TrajectoryTable(run), "table-trajectory");
  if (AnyScores(run)) h << "<h2 id=\"filter\">Dynamic-feature removal</h2>\n" << Html(RemovalTable(run), "table-filter");
}

// The moving pixels and the keypoints on moving pixels per frame, in per cent (the run's first
// variant with ground truth: the share is the dataset's, the same for every variant).
std::vector<Series> ShareOverTime(const RunSummary& run) {
  for (const auto& r : run.results) {
    if (!r.metrics.dynamic_share || r.frames.empty()) continue;
    Series pixels{"moving pixels", "#ff7f0e", {}, {}, false}, keypoints{"moving keypoints", "#1f77b4", {}, {}, false};
    const double t0 = r.frames.front().stamp;
    for (const slam::FrameRow& f : r.frames) {
      if (!f.share) continue;
      pixels.x.push_back(f.stamp - t0), pixels.y.push_back(100 * f.share->pixels.share());
      if (f.share->keypoints) keypoints.x.push_back(f.stamp - t0), keypoints.y.push_back(100 * f.share->keypoints->share());
    }
    std::vector<Series> out = {pixels};
    if (r.metrics.dynamic_share->keypoints) out.push_back(keypoints);
    return out;
  }
  return {};
}

// ATE over time (with ground truth) and the dynamic share over time (with the moving masks), side by side.
void HtmlOverTime(std::ostream& h, const RunSummary& run, const std::vector<Series>* ate) {
  const std::vector<Series> share = ShareOverTime(run);
  if (!ate && share.empty()) return;
  h << "<div class=\"side-by-side\">\n";
  if (ate)
    h << "<div><h2 id=\"ate-over-time\">ATE over time</h2>\n"
      << SvgLinePlot("Translational error per pose", "time (s)", "error (m)", *ate) << "</div>\n";
  if (!share.empty())
    h << "<div><h2 id=\"dynamic-share-over-time\">Dynamic share over time</h2>\n"
      << SvgLinePlot("Pixels and keypoints on moving pixels, per frame", "time (s)", "share (%)", share) << "</div>\n";
  h << "</div>\n";
}

// Trajectories from above, the estimates aligned onto the ground truth as ATE aligns them; beside
// ATE over time, the dynamic share over time.
void HtmlTrajectories(std::ostream& h, const RunSummary& run, const TumDataset& dataset) {
  if (!dataset.groundtruth()) {
    HtmlOverTime(h, run, nullptr);
    return;
  }
  std::vector<Series> top, ate;
  Series gt{"ground truth", "#000000", {}, {}, true};
  for (const Pose& p : dataset.groundtruth()->poses) gt.x.push_back(p.translation().x()), gt.y.push_back(p.translation().y());
  top.push_back(gt);
  for (const auto& r : run.results) {
    if (!r.ate) continue;
    const Trajectory& est = r.trajectory;
    Series s{Name(r), VariantColour(r.metrics.variant), {}, {}, false};
    Series e = s;
    for (size_t m = 0; m < r.ate->matches.size(); ++m) {
      const size_t i = r.ate->matches[m].second;
      const Eigen::Vector3d p = r.ate->gt_from_estimate * (r.ate->scale * est.poses[i].translation());
      s.x.push_back(p.x()), s.y.push_back(p.y());
      e.x.push_back(est.stamps[i] - est.stamps.front());
      e.y.push_back(r.ate->errors[m]);
    }
    top.push_back(s);
    ate.push_back(e);
  }
  h << "<h2 id=\"trajectories\">Trajectories (top view, aligned)</h2>\n"
    << SvgLinePlot("Camera positions, top view", "x (m)", "y (m)", top, true, 640, 480);
  HtmlOverTime(h, run, &ate);
}

void HtmlRemovalBars(std::ostream& h, const RunSummary& run) {
  if (!AnyScores(run)) return;
  std::vector<std::string> groups;
  std::vector<std::vector<double>> values;
  for (const auto& r : run.results) {
    const filter::Evaluation e = Scores(r);
    groups.push_back(Name(r));
    values.push_back({e.moving.Precision(), e.moving.Recall(), e.moving.F1(), e.StaticKept()});
  }
  h << "<h2 id=\"precision-recall\">Precision and recall of the removal</h2>\n"
    << SvgBarChart("Removal of moving features", groups, {"precision", "recall", "F1", "static kept"},
                   {"#d62728", "#1f77b4", "#ff7f0e", "#2ca02c"}, values, 1.0);
}

// Keypoints removed and left for tracking, per frame.
void HtmlCounts(std::ostream& h, const RunSummary& run) {
  std::vector<Series> removed, kept;
  for (const auto& r : run.results) {
    if (r.metrics.variant == filter::Variant::kNone || r.frames.empty()) continue;
    Series s{Name(r), VariantColour(r.metrics.variant), {}, {}, false};
    Series k = s;
    const double t0 = r.frames.front().stamp;
    for (const slam::FrameRow& f : r.frames) {
      s.x.push_back(f.stamp - t0), s.y.push_back(f.filter ? f.filter->removed : 0);
      k.x.push_back(f.stamp - t0), k.y.push_back(f.track ? f.track->usable : 0);
    }
    removed.push_back(s);
    kept.push_back(k);
  }
  if (removed.empty()) return;
  h << "<h2 id=\"counts\">Features removed and kept per frame</h2>\n"
    << SvgLinePlot("Keypoints removed per frame", "time (s)", "keypoints", removed)
    << SvgLinePlot("Keypoints left for tracking per frame", "time (s)", "keypoints", kept);
}

// Three overlays per variant that has them, spread over the sequence, embedded as JPEG data URIs.
void HtmlOverlays(std::ostream& h, const RunSummary& run) {
  bool heading = false;
  for (const auto& r : run.results) {
    const auto dir = r.output / "overlays";
    std::error_code ec;
    if (r.metrics.variant == filter::Variant::kNone || !std::filesystem::is_directory(dir, ec)) continue;
    std::vector<std::filesystem::path> images;
    for (const auto& e : std::filesystem::directory_iterator(dir)) images.push_back(e.path());
    std::sort(images.begin(), images.end());
    if (images.empty()) continue;
    if (!heading) {
      h << "<h2 id=\"overlays\">Overlays</h2>\n<p>Red: removed and moving (TP); orange: removed but static (FP); "
           "magenta: kept but moving (FN); green: kept and static (TN); boxes: the detector's.</p>\n";
      heading = true;
    }
    h << "<h3>" << Name(r) << "</h3>\n";
    const size_t shown = std::min<size_t>(3, images.size());
    for (size_t i = 0; i < shown; ++i) {
      const auto& path = images[(i * images.size()) / shown + images.size() / (2 * shown)];
      const cv::Mat img = cv::imread(path.string(), cv::IMREAD_COLOR);
      if (img.empty()) continue;
      std::vector<uint8_t> jpeg;
      cv::imencode(".jpg", img, jpeg, {cv::IMWRITE_JPEG_QUALITY, 85});
      h << "<figure><img class=\"overlay\" alt=\"" << XmlEscape(path.filename().string())
        << "\" src=\"data:image/jpeg;base64," << Base64(jpeg) << "\"><figcaption>" << Name(r) << ", frame "
        << XmlEscape(path.stem().string()) << " s</figcaption></figure>\n";
    }
  }
}

}  // namespace

std::string ReportHtml(const RunSummary& run, const TumDataset& dataset) {
  std::ostringstream h;
  HtmlHead(h, run);
  HtmlTables(h, run);
  HtmlTrajectories(h, run, dataset);
  HtmlRemovalBars(h, run);
  HtmlCounts(h, run);
  HtmlOverlays(h, run);
  h << "</body></html>\n";
  return h.str();
}

std::map<std::string, slam::VariantMetrics> ReadRunSummary(const std::filesystem::path& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadTextFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string() + ": not JSON: " + e.what());
  }
  if (!j.is_object() || !j.contains("variants") || !j["variants"].is_object())
    throw InputError(path.string() + ": not a doe run summary (no 'variants' object)");
  std::map<std::string, slam::VariantMetrics> variants;
  for (const auto& [name, m] : j["variants"].items())
    variants[name] = slam::MetricsFromJson(m, path.string() + ": variants." + name);
  return variants;
}

int RunOneVariant(const TumDataset& dataset, const slam::SequenceOptions& options, const std::filesystem::path& output,
                  bool quiet, bool json) {
  const bool tracking = options.kind != slam::TrackerKind::kNone;
  const long frames = static_cast<long>(filter::FramesToRun(dataset, options.pipeline.max_frames));
  const std::atomic<bool>* interrupted = CatchInterrupts();
  Progress progress(tracking ? "track" : "filter", frames, quiet);
  const slam::VariantResult r =
      slam::RunSequence(dataset, options, {{options.filter.variant, output}}, [&](int d) { progress.Update(d); }, interrupted)
          .front();
  progress.Finish("");
  const slam::VariantMetrics& m = r.metrics;
  if (!m.ground_truth && !quiet)
    std::fprintf(stderr, "doe: note: %s has no ground-truth masks (moving/, instances.json): no per-feature scores\n",
                 dataset.root().c_str());
  if (m.tracking && !m.tracking->evaluation_note.empty() && !quiet)
    std::fprintf(stderr, "doe: note: %s%s\n", m.tracking->ate ? "" : "no trajectory error: ",
                 m.tracking->evaluation_note.c_str());
  if (json) {
    std::printf("%s\n", slam::MetricsJson(m).dump(2).c_str());
    return 0;
  }
  std::printf("variant %s%s: %d frames\n", Name(r),
              m.tracking ? (std::string(", tracker ") + slam::TrackerKindName(m.tracking->tracker)).c_str() : "", m.frames);
  if (const auto& t = m.tracking) {
    std::printf("  %ld tracked (%ld relocalised, %ld re-initialised), %ld lost, %d keyframes\n", t->tracked(),
                t->status[slam::TrackStatus::kRelocalised], std::max(0L, t->status[slam::TrackStatus::kInitialised] - 1),
                t->status[slam::TrackStatus::kLost], t->keyframes);
    if (t->ate)
      std::printf("  ATE RMSE %.4f m (mean %.4f, max %.4f, %zu poses)\n", t->ate->rmse, t->ate->mean, t->ate->max,
                  t->ate->count);
    if (t->rpe_translation && t->rpe_rotation_deg)
      std::printf("  RPE per 1 s RMSE %.4f m, %.3f deg (%zu pairs)\n", t->rpe_translation->rmse,
                  t->rpe_rotation_deg->rmse, t->rpe_translation->count);
  }
  if (const auto& f = m.filter) {
    std::printf("  filter: %ld keypoints, %ld removed; degenerate frames: %ld too few matches, %ld homography\n",
                f->keypoints, f->removed, f->degenerate[filter::Degeneracy::kTooFewMatches],
                f->degenerate[filter::Degeneracy::kHomography]);
    if (const auto& e = f->evaluation) {
      const filter::Confusion& c = e->moving;
      std::printf("  moving features: precision %s  recall %s  F1 %s  (TP %ld FP %ld FN %ld TN %ld)\n",
                  Fixed(c.Precision(), 3).c_str(), Fixed(c.Recall(), 3).c_str(), Fixed(c.F1(), 3).c_str(), c.tp, c.fp,
                  c.fn, c.tn);
      std::printf("  static features kept %s, static features inside boxes kept %s\n", Fixed(e->StaticKept(), 3).c_str(),
                  Fixed(e->StaticInBoxKept(), 3).c_str());
      std::printf("  on moving silhouettes (within %d px of a moving pixel): %ld of the %ld false positives; precision without them %s\n",
                  filter::kSilhouettePx, e->fp_at_silhouette, c.fp, Fixed(e->PrecisionOffSilhouettes(), 3).c_str());
    }
  }
  if (m.dynamic_share) std::printf("  %s\n", DynamicShareLine(*m.dynamic_share).c_str());
  const slam::StageTimings& ms = m.ms_per_frame;
  std::printf("  ms per frame: inputs %.2f, ORB %.2f, matching %.2f, filter %.2f, track %.2f, total %.2f\n", ms.io,
              ms.orb, ms.match, ms.filter, ms.track, ms.total());
  std::printf("  camera: %s; boxes: %s\n  results in %s (metrics.json, frames.csv%s%s%s)\n", m.camera.c_str(),
              m.detections.c_str(), output.c_str(), tracking ? ", trajectory.txt" : "",
              options.features_csv ? ", features.csv" : "", options.overlay_every > 0 ? ", overlays/" : "");
  return 0;
}

void WriteRunReport(const RunSummary& run, const TumDataset& dataset, const std::filesystem::path& folder) {
  WriteTextFileAtomic(folder / "summary.json", SummaryJson(run).dump(2) + "\n");
  WriteTextFileAtomic(folder / "summary.md", SummaryMarkdown(run));
  WriteTextFileAtomic(folder / "report.html", ReportHtml(run, dataset));
}

}  // namespace doe::cli
