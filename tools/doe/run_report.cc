#include "tools/doe/run_report.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/text.h"
#include "tools/doe/number_format.h"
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
  }
  return "#000000";
}


std::string Percent(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%+.1f %%", v);
  return buf;
}

const slam::SequenceTrackResult* Baseline(const RunSummary& run) {
  for (const auto& r : run.results)
    if (r.variant == filter::Variant::kNone) return &r;
  return nullptr;
}

double AteRmse(const slam::SequenceTrackResult& r) { return r.ate ? r.ate->stats.rmse : NAN; }
double RpeT(const slam::SequenceTrackResult& r) { return r.rpe ? r.rpe->translation.rmse : NAN; }
double RpeR(const slam::SequenceTrackResult& r) { return r.rpe ? r.rpe->rotation_deg.rmse : NAN; }

// One frames.csv as columns of numbers (status as text).
struct FrameRows {
  std::vector<double> stamp, usable, removed;
  std::vector<std::string> status;
};

FrameRows ReadFrames(const std::filesystem::path& csv) {
  FrameRows rows;
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    if (f.size() < 4) continue;
    rows.stamp.push_back(std::stod(f[0]));
    rows.status.push_back(f[1]);
    rows.usable.push_back(std::stod(f[2]));
    rows.removed.push_back(std::stod(f[3]));
  }
  return rows;
}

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

}  // namespace

double ImprovementPercent(double baseline, double value) {
  if (!std::isfinite(baseline) || !std::isfinite(value) || baseline <= 0) return NAN;
  return 100.0 * (baseline - value) / baseline;
}

nlohmann::json SummaryJson(const RunSummary& run) {
  nlohmann::json j = {{"source", run.source},
                      {"dataset", run.dataset.string()},
                      {"rendered", run.rendered},
                      {"render_seconds", run.render_seconds},
                      {"track_seconds", run.track_seconds},
                      {"variants", nlohmann::json::object()}};
  const slam::SequenceTrackResult* none = Baseline(run);
  for (const auto& r : run.results) {
    nlohmann::json m = nlohmann::json::parse(ReadTextFile(r.output / "metrics.json"));
    m["results"] = (run.output / filter::VariantName(r.variant)).string();
    if (none && r.ate && none->ate) {
      m["ate_improvement_percent"] = ImprovementPercent(AteRmse(*none), AteRmse(r));
      m["rpe_translation_improvement_percent"] = ImprovementPercent(RpeT(*none), RpeT(r));
      m["rpe_rotation_improvement_percent"] = ImprovementPercent(RpeR(*none), RpeR(r));
    }
    j["variants"][filter::VariantName(r.variant)] = m;
  }
  if (!run.results.empty()) j["frames"] = run.results.front().frames;
  return j;
}

std::string SummaryMarkdown(const RunSummary& run) {
  const slam::SequenceTrackResult* none = Baseline(run);
  std::ostringstream o;
  o << "## " << run.source << " (" << (run.results.empty() ? 0 : run.results.front().frames) << " frames)\n\n";
  o << "Trajectory error (ATE: se3 alignment; RPE: per 1 s), improvement over `none` in per cent:\n\n";
  o << "| variant | ATE RMSE (m) | ATE impr. | RPE trans. RMSE (m/s) | RPE impr. | RPE rot. RMSE (deg/s) | RPE rot. impr. | frames tracked |\n";
  o << "|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : run.results) {
    o << "| " << filter::VariantName(r.variant) << " | " << Fixed(AteRmse(r), 4) << " | "
      << (none ? Percent(ImprovementPercent(AteRmse(*none), AteRmse(r))) : "-") << " | " << Fixed(RpeT(r), 4) << " | "
      << (none ? Percent(ImprovementPercent(RpeT(*none), RpeT(r))) : "-") << " | " << Fixed(RpeR(r), 3) << " | "
      << (none ? Percent(ImprovementPercent(RpeR(*none), RpeR(r))) : "-") << " | " << r.tracked() << " / " << r.frames
      << " |\n";
  }
  const bool any_masks = !run.results.empty() && run.results.front().has_ground_truth_masks;
  if (any_masks) {
    o << "\nDynamic-feature removal against the ground-truth moving mask (all frames, all keypoints):\n\n";
    o << "| variant | precision | recall | F1 | static kept | static in boxes kept | removed per frame |\n";
    o << "|---|---|---|---|---|---|---|\n";
    for (const auto& r : run.results) {
      const filter::Confusion& c = r.filter_total.moving;
      o << "| " << filter::VariantName(r.variant) << " | " << Fixed(c.Precision(), 3) << " | "
        << Fixed(c.Recall(), 3) << " | " << Fixed(c.F1(), 3) << " | "
        << Fixed(r.filter_total.StaticKept(), 3) << " | " << Fixed(r.filter_total.StaticInBoxKept(), 3) << " | "
        << Fixed(static_cast<double>(r.removed) / std::max(1, r.frames), 1) << " |\n";
    }
  }
  o << "\nms per frame (one pass: images, ORB and matching shared by the variants): ";
  if (!run.results.empty()) {
    const auto& f = run.results.front();
    o << "ORB " << Fixed(f.ms_orb, 1) << ", matching " << Fixed(f.ms_match, 1);
    for (const auto& r : run.results)
      o << "; " << filter::VariantName(r.variant) << " filter " << Fixed(r.ms_filter, 2) << " + track "
        << Fixed(r.ms_track, 1);
  }
  o << ".\n";
  return o.str();
}

std::string ReportHtml(const RunSummary& run, const TumDataset& dataset) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>doe run: " << XmlEscape(run.source)
    << "</title>\n<style>body{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}"
       "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}"
       "th{background:#f4f4f4}td:first-child{text-align:left}figure{display:inline-block;margin:4px}"
       "figcaption{font-size:12px;color:#555}img{max-width:480px}</style></head><body>\n";
  h << "<h1>doe run: " << XmlEscape(run.source) << "</h1>\n<p>Dataset <code>" << XmlEscape(run.dataset.string())
    << "</code>" << (run.rendered ? ", rendered by this run in " + Fixed(run.render_seconds, 1) + " s" : "")
    << "; filter and tracking of all variants " << Fixed(run.track_seconds, 1) << " s.</p>\n";

  // Tables (the same content as summary.md).
  const slam::SequenceTrackResult* none = Baseline(run);
  h << "<h2 id=\"trajectory-error\">Trajectory error</h2>\n<table id=\"table-trajectory\"><tr><th>variant</th><th>ATE RMSE (m)"
       "</th><th>improvement</th><th>RPE trans. (m/s)</th><th>improvement</th><th>RPE rot. (deg/s)</th><th>frames "
       "tracked</th></tr>\n";
  for (const auto& r : run.results)
    h << "<tr><td>" << filter::VariantName(r.variant) << "</td><td>" << Fixed(AteRmse(r), 4) << "</td><td>"
      << (none ? Percent(ImprovementPercent(AteRmse(*none), AteRmse(r))) : "-") << "</td><td>" << Fixed(RpeT(r), 4)
      << "</td><td>" << (none ? Percent(ImprovementPercent(RpeT(*none), RpeT(r))) : "-") << "</td><td>"
      << Fixed(RpeR(r), 3) << "</td><td>" << r.tracked() << " / " << r.frames << "</td></tr>\n";
  h << "</table>\n";
  const bool masks = !run.results.empty() && run.results.front().has_ground_truth_masks;
  if (masks) {
    h << "<h2 id=\"filter\">Dynamic-feature removal</h2>\n<table id=\"table-filter\"><tr><th>variant</th><th>precision"
         "</th><th>recall</th><th>F1</th><th>static kept</th><th>static in boxes kept</th></tr>\n";
    for (const auto& r : run.results) {
      const filter::Confusion& c = r.filter_total.moving;
      h << "<tr><td>" << filter::VariantName(r.variant) << "</td><td>" << Fixed(c.Precision(), 3) << "</td><td>"
        << Fixed(c.Recall(), 3) << "</td><td>" << Fixed(c.F1(), 3) << "</td><td>"
        << Fixed(r.filter_total.StaticKept(), 3) << "</td><td>" << Fixed(r.filter_total.StaticInBoxKept(), 3)
        << "</td></tr>\n";
    }
    h << "</table>\n";
  }

  // Trajectories, top view, estimates aligned onto the ground truth as ATE aligns them.
  if (dataset.groundtruth()) {
    std::vector<Series> top, ate;
    Series gt{"ground truth", "#000000", {}, {}, true};
    for (const Pose& p : dataset.groundtruth()->poses) gt.x.push_back(p.translation().x()), gt.y.push_back(p.translation().y());
    top.push_back(gt);
    for (const auto& r : run.results) {
      if (!r.ate) continue;
      const TrajectoryFile est = ReadTumTrajectory(r.output / "trajectory.txt");
      Series s{filter::VariantName(r.variant), VariantColour(r.variant), {}, {}, false};
      Series e = s;
      for (size_t m = 0; m < r.ate->matches.size(); ++m) {
        const size_t i = r.ate->matches[m].second;
        const Eigen::Vector3d p = r.ate->gt_from_estimate * (r.ate->scale * est.trajectory.poses[i].translation());
        s.x.push_back(p.x()), s.y.push_back(p.y());
        e.x.push_back(est.trajectory.stamps[i] - est.trajectory.stamps.front());
        e.y.push_back(r.ate->errors[m]);
      }
      top.push_back(s);
      ate.push_back(e);
    }
    h << "<h2 id=\"trajectories\">Trajectories (top view, aligned)</h2>\n"
      << SvgLinePlot("Camera positions, top view", "x (m)", "y (m)", top, true, 640, 480);
    h << "<h2 id=\"ate-over-time\">ATE over time</h2>\n" << SvgLinePlot("Translational error per pose", "time (s)", "error (m)", ate);
  }
  if (masks) {
    std::vector<std::string> groups;
    std::vector<std::vector<double>> values;
    for (const auto& r : run.results) {
      const filter::Confusion& c = r.filter_total.moving;
      groups.push_back(filter::VariantName(r.variant));
      values.push_back({c.Precision(), c.Recall(), c.F1(), r.filter_total.StaticKept()});
    }
    h << "<h2 id=\"precision-recall\">Precision and recall of the removal</h2>\n"
      << SvgBarChart("Removal of moving features", groups, {"precision", "recall", "F1", "static kept"},
                     {"#d62728", "#1f77b4", "#ff7f0e", "#2ca02c"}, values, 1.0);
  }
  {
    std::vector<Series> removed, kept;
    for (const auto& r : run.results) {
      if (r.variant == filter::Variant::kNone) continue;
      const FrameRows f = ReadFrames(r.output / "frames.csv");
      Series s{filter::VariantName(r.variant), VariantColour(r.variant), {}, {}, false};
      Series k = s;
      for (size_t i = 0; i < f.stamp.size(); ++i) {
        s.x.push_back(f.stamp[i] - f.stamp.front()), s.y.push_back(f.removed[i]);
        k.x.push_back(f.stamp[i] - f.stamp.front()), k.y.push_back(f.usable[i]);
      }
      removed.push_back(s);
      kept.push_back(k);
    }
    if (!removed.empty())
      h << "<h2 id=\"counts\">Features removed and kept per frame</h2>\n"
        << SvgLinePlot("Keypoints removed per frame", "time (s)", "keypoints", removed)
        << SvgLinePlot("Keypoints left for tracking per frame", "time (s)", "keypoints", kept);
  }
  // Overlays of the frames with the most removed keypoints, for every variant that has overlays.
  bool heading = false;
  for (const auto& r : run.results) {
    const auto dir = r.output / "overlays";
    std::error_code ec;
    if (r.variant == filter::Variant::kNone || !std::filesystem::is_directory(dir, ec)) continue;
    std::vector<std::filesystem::path> images;
    for (const auto& e : std::filesystem::directory_iterator(dir)) images.push_back(e.path());
    std::sort(images.begin(), images.end());
    if (images.empty()) continue;
    if (!heading) {
      h << "<h2 id=\"overlays\">Overlays</h2>\n<p>Red: removed and moving (TP); orange: removed but static (FP); "
           "magenta: kept but moving (FN); green: kept and static (TN); boxes: the detector's.</p>\n";
      heading = true;
    }
    h << "<h3>" << filter::VariantName(r.variant) << "</h3>\n";
    const size_t shown = std::min<size_t>(3, images.size());
    for (size_t i = 0; i < shown; ++i) {
      const auto& path = images[(i * images.size()) / shown + images.size() / (2 * shown)];
      const cv::Mat img = cv::imread(path.string(), cv::IMREAD_COLOR);
      if (img.empty()) continue;
      std::vector<uint8_t> jpeg;
      cv::imencode(".jpg", img, jpeg, {cv::IMWRITE_JPEG_QUALITY, 85});
      h << "<figure><img class=\"overlay\" alt=\"" << XmlEscape(path.filename().string())
        << "\" src=\"data:image/jpeg;base64," << Base64(jpeg) << "\"><figcaption>"
        << filter::VariantName(r.variant) << ", frame " << XmlEscape(path.stem().string()) << " s</figcaption></figure>\n";
    }
  }
  h << "</body></html>\n";
  return h.str();
}

void WriteRunReport(const RunSummary& run, const TumDataset& dataset, const std::filesystem::path& folder) {
  WriteTextFileAtomic(folder / "summary.json", SummaryJson(run).dump(2) + "\n");
  WriteTextFileAtomic(folder / "summary.md", SummaryMarkdown(run));
  WriteTextFileAtomic(folder / "report.html", ReportHtml(run, dataset));
}

}  // namespace doe::cli
