// doe score DATASET -o OUT (--keypoints FILE.csv | --masks DIR): a filter that is not doe's, scored
// against a rendered dataset's ground truth (filter/external_score.h): per frame and overall, in
// metrics.json, frames.csv, summary.md and report.html, as `doe filter` and `doe run` report theirs.
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/image.h"
#include "core/output_folder.h"
#include "core/text.h"
#include "core/tum_dataset.h"
#include "filter/dynamic_filter.h"
#include "filter/external_score.h"
#include "filter/frame_inputs.h"
#include "filter/variant_filter.h"
#include "tools/doe/command.h"
#include "tools/doe/flags.h"
#include "tools/doe/number_format.h"
#include "tools/doe/progress.h"
#include "tools/doe/report_table.h"
#include "tools/doe/svg_plot.h"

namespace doe::cli {

namespace {

struct ScoreFlags {
  std::string dataset, output, keypoints, masks, detections, detector;
  int threads = 0;
  bool force = false, quiet = false, json = false;
};

// Runs work(k) for every frame, a chunk of frames at a time over the worker threads, with progress and
// Ctrl-C between chunks. An error is reported for the earliest frame that had one, whatever the
// thread count.
void ForEachFrame(size_t frames, const std::string& label, bool quiet, const std::function<void(size_t)>& work) {
  const std::atomic<bool>* interrupted = CatchInterrupts();
  Progress progress(label, static_cast<long>(frames), quiet);
  std::vector<std::string> errors(frames);
  constexpr size_t kChunk = 64;
  for (size_t begin = 0; begin < frames; begin += kChunk) {
    const size_t end = std::min(frames, begin + kChunk);
    tbb::parallel_for(begin, end, [&](size_t k) {
      try {
        work(k);
      } catch (const InputError& e) {
        errors[k] = e.what();
      }
    });
    for (size_t k = begin; k < end; ++k)
      if (!errors[k].empty()) throw InputError(errors[k]);
    if (interrupted->load()) throw InputError("interrupted: no results written");
    progress.Update(static_cast<long>(end));
  }
  progress.Finish("");
}

std::string Csv(double v, int digits) { return std::isfinite(v) ? Fixed(v, digits) : ""; }

std::string HtmlPage(const std::string& title, const std::string& intro, const std::string& body) {
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + XmlEscape(title) +
         "</title>\n<style>body{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}"
         "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}"
         "th{background:#f4f4f4}td:first-child{text-align:left}svg{max-width:100%;height:auto}</style></head><body>\n"
         "<h1>" + XmlEscape(title) + "</h1>\n<p>" + XmlEscape(intro) + "</p>\n" + body + "</body></html>\n";
}

// Per-frame values over time, frames without a score left out.
Series OverTime(const std::string& label, const std::string& colour, const TumDataset& dataset,
                const std::vector<bool>& scored, const std::function<double(size_t)>& value) {
  Series s{label, colour, {}, {}, false};
  for (size_t k = 0; k < scored.size(); ++k) {
    const double v = value(k);
    if (!scored[k] || !std::isfinite(v)) continue;
    s.x.push_back(dataset.stamp(k) - dataset.stamp(0));
    s.y.push_back(v);
  }
  return s;
}

void PrintOrJson(const nlohmann::json& metrics, bool json, const std::string& lines) {
  if (json) std::printf("%s\n", metrics.dump(2).c_str());
  else std::printf("%s", lines.c_str());
}

// The four outputs of a score, then the folder committed.
void WriteScore(OutputFolder& out, const nlohmann::json& metrics, const std::string& frames_csv,
                const std::string& summary_md, const std::string& report_html) {
  WriteTextFileAtomic(out.path() / "metrics.json", metrics.dump(2) + "\n");
  WriteTextFileAtomic(out.path() / "frames.csv", frames_csv);
  WriteTextFileAtomic(out.path() / "summary.md", summary_md);
  WriteTextFileAtomic(out.path() / "report.html", report_html);
  out.Commit();
}

cv::Size ImageSize(const TumDataset& dataset) {
  return ReadColorImage(dataset.root() / dataset.rgb()[dataset.frames()[0].first].path).size();
}

int ScoreKeypoints(const ScoreFlags& flags, const TumDataset& dataset, const filter::GroundTruthMasks& truth,
                   OutputFolder& out) {
  const cv::Size size = ImageSize(dataset);
  const filter::JudgedKeypoints judged = filter::ReadJudgedKeypoints(flags.keypoints, dataset, size);
  const filter::DetectionProvider boxes(dataset, DetectionSourceFromFlags(flags.detections, flags.detector),
                                        flags.detections);
  const filter::FilterOptions box_options;  // doe filter's selection of dynamic-class boxes
  std::vector<filter::Evaluation> per_frame(dataset.size());
  std::vector<bool> scored(dataset.size());
  ForEachFrame(dataset.size(), "score", flags.quiet, [&](size_t k) {
    if (judged.frames[k].empty()) return;
    cv::Mat moving, instance;
    truth.Load(k, size, &moving, &instance);
    cv::Mat color;
    if (flags.detector == "hog") color = dataset.LoadFrame(k).color;
    const std::vector<cv::Rect2d> dynamic_boxes = filter::SelectDynamicBoxes(boxes.At(dataset.stamp(k), color), box_options);
    per_frame[k] = filter::EvaluateJudged(judged.frames[k], moving, instance, truth.dynamic_ids(), dynamic_boxes);
    scored[k] = true;
  });
  filter::Evaluation total;
  long removed = 0;
  std::string csv = "timestamp,keypoints,removed,tp,fp,fn,tn,precision,recall,f1,static_kept,static_in_box_kept\n";
  for (size_t k = 0; k < dataset.size(); ++k) {
    if (!scored[k]) continue;
    const filter::Evaluation& e = per_frame[k];
    total.Add(e);
    const filter::Confusion& c = e.moving;
    removed += c.tp + c.fp;
    csv += FormatStamp(dataset.stamp(k)) + "," + std::to_string(c.tp + c.fp + c.fn + c.tn) + "," +
           std::to_string(c.tp + c.fp) + "," + std::to_string(c.tp) + "," + std::to_string(c.fp) + "," +
           std::to_string(c.fn) + "," + std::to_string(c.tn) + "," + Csv(c.Precision(), 6) + "," +
           Csv(c.Recall(), 6) + "," + Csv(c.F1(), 6) + "," + Csv(e.StaticKept(), 6) + "," +
           Csv(e.StaticInBoxKept(), 6) + "\n";
  }
  nlohmann::json metrics = {{"mode", "keypoints"},
                            {"dataset", dataset.root().string()},
                            {"keypoints_file", flags.keypoints},
                            {"detections", boxes.description()},
                            {"frames", dataset.size()},
                            {"frames_scored", judged.frames_listed},
                            {"keypoints", judged.rows},
                            {"removed", removed},
                            {"filter", filter::EvaluationJson(total)}};
  const filter::Confusion& c = total.moving;
  const Table table{{"keypoints", "removed", "precision", "recall", "F1", "static kept", "static in boxes kept",
                     "precision off silhouettes"},
                    {{std::to_string(judged.rows), std::to_string(removed), Fixed(c.Precision(), 3), Fixed(c.Recall(), 3),
                      Fixed(c.F1(), 3), Fixed(total.StaticKept(), 3), Fixed(total.StaticInBoxKept(), 3),
                      Fixed(total.PrecisionOffSilhouettes(), 3)}}};
  const std::string intro = "Keypoints of " + flags.keypoints + " (" + std::to_string(judged.rows) + " in " +
                            std::to_string(judged.frames_listed) + " of " + std::to_string(dataset.size()) +
                            " frames) against the moving masks of " + dataset.root().string() + "; boxes: " +
                            boxes.description() + ".";
  const std::string md = "# doe score: keypoints\n\n" + intro + "\n\n" + Markdown(table);
  const std::vector<Series> series = {
      OverTime("precision", "#1f77b4", dataset, scored, [&](size_t k) { return per_frame[k].moving.Precision(); }),
      OverTime("recall", "#ff7f0e", dataset, scored, [&](size_t k) { return per_frame[k].moving.Recall(); })};
  const std::string html =
      HtmlPage("doe score: keypoints", intro,
               "<h2>Dynamic-feature removal</h2>\n" + Html(table, "table-keypoints") + "<h2>Per frame</h2>\n" +
                   SvgLinePlot("Precision and recall per frame", "time (s)", "", series));
  WriteScore(out, metrics, csv, md, html);
  char lines[1024];
  std::snprintf(lines, sizeof(lines),
                "keypoints: %ld in %ld of %zu frames, %ld removed\n"
                "  moving features: precision %s  recall %s  F1 %s  (TP %ld FP %ld FN %ld TN %ld)\n"
                "  static features kept %s, static features inside boxes kept %s\n"
                "  results in %s (metrics.json, frames.csv, summary.md, report.html)\n",
                judged.rows, judged.frames_listed, dataset.size(), removed, Fixed(c.Precision(), 3).c_str(),
                Fixed(c.Recall(), 3).c_str(), Fixed(c.F1(), 3).c_str(), c.tp, c.fp, c.fn, c.tn,
                Fixed(total.StaticKept(), 3).c_str(), Fixed(total.StaticInBoxKept(), 3).c_str(), flags.output.c_str());
  PrintOrJson(metrics, flags.json, lines);
  return 0;
}

nlohmann::json PixelJson(const filter::PixelConfusion& c, double mean_iou) {
  return {{"precision", c.Precision()}, {"recall", c.Recall()}, {"iou", c.Iou()}, {"mean_iou", mean_iou},
          {"tp", c.tp},   {"fp", c.fp},   {"fn", c.fn},   {"tn", c.tn}};
}

int ScoreMasks(const ScoreFlags& flags, const TumDataset& dataset, const filter::GroundTruthMasks& truth,
               OutputFolder& out) {
  const std::vector<std::filesystem::path> files = filter::ListFrameMasks(flags.masks, dataset);
  std::vector<bool> scored(dataset.size());
  for (size_t k = 0; k < files.size(); ++k) scored[k] = !files[k].empty();
  const long frames_scored = std::count(scored.begin(), scored.end(), true);
  if (frames_scored == 0) throw InputError(flags.masks + ": no <timestamp>.png masks");
  const cv::Size size = ImageSize(dataset);
  // Instance id -> 255 for dynamic instances (people and movers), as a lookup over the 16-bit mask.
  const std::vector<bool>& dynamic_ids = truth.dynamic_ids();
  std::vector<filter::MaskScore> per_frame(dataset.size());
  ForEachFrame(dataset.size(), "score", flags.quiet, [&](size_t k) {
    if (!scored[k]) return;
    const cv::Mat predicted = filter::ReadPredictedMask(files[k], size);
    cv::Mat moving, instance;
    truth.Load(k, size, &moving, &instance);
    if (instance.empty())
      throw InputError((dataset.root() / "mask").string() + ": no instance mask for the frame at " +
                       FormatStamp(dataset.stamp(k)) + " (needed for the dynamic-instance scores)");
    cv::Mat dynamic(instance.size(), CV_8UC1);
    for (int r = 0; r < instance.rows; ++r) {
      const uint16_t* id = instance.ptr<uint16_t>(r);
      uint8_t* d = dynamic.ptr<uint8_t>(r);
      for (int c = 0; c < instance.cols; ++c) d[c] = id[c] < dynamic_ids.size() && dynamic_ids[id[c]] ? 255 : 0;
    }
    per_frame[k] = filter::ScoreMask(predicted, moving, dynamic);
  });
  filter::MaskScore total;
  double iou_sum[4] = {0, 0, 0, 0};
  long iou_frames[4] = {0, 0, 0, 0};
  std::string csv =
      "timestamp,predicted_pixels,moving_pixels,precision,recall,iou,precision_tolerant,recall_tolerant,iou_tolerant,"
      "instance_pixels,instance_precision,instance_recall,instance_iou,instance_iou_tolerant\n";
  for (size_t k = 0; k < dataset.size(); ++k) {
    if (!scored[k]) continue;
    const filter::MaskScore& s = per_frame[k];
    total.Add(s);
    const filter::PixelConfusion* all[4] = {&s.moving, &s.moving_tolerant, &s.instance, &s.instance_tolerant};
    for (int i = 0; i < 4; ++i)
      if (std::isfinite(all[i]->Iou())) iou_sum[i] += all[i]->Iou(), ++iou_frames[i];
    csv += FormatStamp(dataset.stamp(k)) + "," + std::to_string(s.moving.tp + s.moving.fp) + "," +
           std::to_string(s.moving.tp + s.moving.fn) + "," + Csv(s.moving.Precision(), 6) + "," +
           Csv(s.moving.Recall(), 6) + "," + Csv(s.moving.Iou(), 6) + "," + Csv(s.moving_tolerant.Precision(), 6) + "," +
           Csv(s.moving_tolerant.Recall(), 6) + "," + Csv(s.moving_tolerant.Iou(), 6) + "," +
           std::to_string(s.instance.tp + s.instance.fn) + "," + Csv(s.instance.Precision(), 6) + "," +
           Csv(s.instance.Recall(), 6) + "," + Csv(s.instance.Iou(), 6) + "," + Csv(s.instance_tolerant.Iou(), 6) + "\n";
  }
  auto mean = [&](int i) { return iou_frames[i] > 0 ? iou_sum[i] / static_cast<double>(iou_frames[i]) : NAN; };
  nlohmann::json metrics = {
      {"mode", "masks"},
      {"dataset", dataset.root().string()},
      {"masks", flags.masks},
      {"frames", dataset.size()},
      {"frames_scored", frames_scored},
      {"frames_without_mask", static_cast<long>(dataset.size()) - frames_scored},
      {"boundary_band_px", filter::kBoundaryBandPx},
      {"against_moving", {{"strict", PixelJson(total.moving, mean(0))}, {"tolerant", PixelJson(total.moving_tolerant, mean(1))}}},
      {"against_dynamic_instances",
       {{"strict", PixelJson(total.instance, mean(2))}, {"tolerant", PixelJson(total.instance_tolerant, mean(3))}}}};
  Table table{{"truth", "band", "precision", "recall", "IoU", "mean IoU per frame"}, {}};
  const std::string band = std::to_string(filter::kBoundaryBandPx) + " px ignored";
  const std::pair<const char*, const filter::PixelConfusion*> rows[4] = {
      {"moving pixels", &total.moving}, {"moving pixels", &total.moving_tolerant},
      {"dynamic instances", &total.instance}, {"dynamic instances", &total.instance_tolerant}};
  for (int i = 0; i < 4; ++i)
    table.rows.push_back({rows[i].first, i % 2 ? band : "strict", Fixed(rows[i].second->Precision(), 3),
                          Fixed(rows[i].second->Recall(), 3), Fixed(rows[i].second->Iou(), 3), Fixed(mean(i), 3)});
  const std::string intro = "Masks of " + flags.masks + " (" + std::to_string(frames_scored) + " of " +
                            std::to_string(dataset.size()) + " frames) against the ground truth of " +
                            dataset.root().string() + "; pooled over the frames, and the mean of the frames' IoU.";
  const std::string md = "# doe score: masks\n\n" + intro + "\n\n" + Markdown(table);
  const std::vector<Series> series = {
      OverTime("IoU, moving", "#1f77b4", dataset, scored, [&](size_t k) { return per_frame[k].moving.Iou(); }),
      OverTime("IoU, moving, band ignored", "#1f77b4", dataset, scored,
               [&](size_t k) { return per_frame[k].moving_tolerant.Iou(); }),
      OverTime("IoU, dynamic instances", "#ff7f0e", dataset, scored, [&](size_t k) { return per_frame[k].instance.Iou(); })};
  Series dashed = series[1];
  dashed.dashed = true;
  const std::string html = HtmlPage("doe score: masks", intro,
                                    "<h2>Pixels</h2>\n" + Html(table, "table-masks") + "<h2>Per frame</h2>\n" +
                                        SvgLinePlot("IoU per frame", "time (s)", "", {series[0], dashed, series[2]}));
  WriteScore(out, metrics, csv, md, html);
  char lines[1024];
  std::snprintf(lines, sizeof(lines),
                "masks: %ld of %zu frames\n"
                "  moving pixels: precision %s  recall %s  IoU %s  (%s px band ignored: %s / %s / %s)\n"
                "  dynamic instances: precision %s  recall %s  IoU %s  (band ignored: IoU %s)\n"
                "  results in %s (metrics.json, frames.csv, summary.md, report.html)\n",
                frames_scored, dataset.size(), Fixed(total.moving.Precision(), 3).c_str(),
                Fixed(total.moving.Recall(), 3).c_str(), Fixed(total.moving.Iou(), 3).c_str(),
                std::to_string(filter::kBoundaryBandPx).c_str(), Fixed(total.moving_tolerant.Precision(), 3).c_str(),
                Fixed(total.moving_tolerant.Recall(), 3).c_str(), Fixed(total.moving_tolerant.Iou(), 3).c_str(),
                Fixed(total.instance.Precision(), 3).c_str(), Fixed(total.instance.Recall(), 3).c_str(),
                Fixed(total.instance.Iou(), 3).c_str(), Fixed(total.instance_tolerant.Iou(), 3).c_str(),
                flags.output.c_str());
  PrintOrJson(metrics, flags.json, lines);
  return 0;
}

int RunScore(const ScoreFlags& flags) {
  if (flags.keypoints.empty() == flags.masks.empty())
    throw InputError("doe score: give one of --keypoints FILE.csv or --masks DIR");
  const TumDataset dataset = TumDataset::Open(flags.dataset);
  for (const std::string& w : dataset.warnings()) std::fprintf(stderr, "doe: warning: %s\n", w.c_str());
  const filter::GroundTruthMasks truth(dataset);
  if (!truth.available())
    throw InputError(flags.dataset + ": no ground-truth masks (moving/, instances.json): doe score needs a dataset "
                     "rendered by doe render");
  const int threads = flags.threads > 0 ? flags.threads : static_cast<int>(tbb::info::default_concurrency());
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
  OutputFolder out(flags.output, flags.force);
  return flags.masks.empty() ? ScoreKeypoints(flags, dataset, truth, out) : ScoreMasks(flags, dataset, truth, out);
}

}  // namespace

Command AddScoreCommand(CLI::App& root) {
  auto flags = std::make_shared<ScoreFlags>();
  CLI::App* app = root.add_subcommand(
      "score",
      "Score a dynamic-feature filter that is not doe's against a rendered DATASET's ground truth:\n"
      "  --keypoints FILE.csv  rows 'timestamp,x,y,label' (label dynamic or static), one per keypoint the\n"
      "                        filter judged: precision, recall, F1, static kept, as doe filter scores its own;\n"
      "  --masks DIR           DIR/<timestamp>.png, 8-bit, non-zero = dynamic: pixel precision, recall and IoU\n"
      "                        against moving/ and the dynamic instances, strict and with a 2 px boundary band\n"
      "                        ignored.\n"
      "Writes OUT/metrics.json, OUT/frames.csv, OUT/summary.md and OUT/report.html.");
  app->add_option("DATASET", flags->dataset, "dataset folder (rendered by doe render)")->required();
  app->add_option("-o,--output", flags->output, "results folder to create")->required();
  auto* keypoints = app->add_option("--keypoints", flags->keypoints, "the keypoints an external filter judged (CSV)");
  auto* masks = app->add_option("--masks", flags->masks, "a folder of per-frame dynamic masks (PNG)");
  keypoints->excludes(masks);
  app->add_option("--detections", flags->detections,
                  "--keypoints: a detections.json for 'static kept in boxes' instead of the dataset's own");
  app->add_option("--detector", flags->detector, "--keypoints: hog or none instead of the dataset's boxes")
      ->check(CLI::IsMember({"hog", "none", "sim"}));
  app->add_option("--threads", flags->threads, "worker threads (default: all cores)")->check(CLI::Range(1, 256));
  app->add_flag("--force", flags->force, "replace the output folder if it exists");
  app->add_flag("-q,--quiet", flags->quiet, "no progress on stderr");
  app->add_flag("--json", flags->json, "print metrics.json instead of the summary lines");
  return {app, [flags] { return RunScore(*flags); }};
}

}  // namespace doe::cli
