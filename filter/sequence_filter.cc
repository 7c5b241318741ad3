#include "filter/sequence_filter.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <system_error>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/image.h"
#include "core/output_folder.h"
#include "core/text.h"
#include "filter/overlay.h"

namespace doe::filter {

void SequenceFilterOptions::Check() const {
  filter.Check();
  orb.Check();
  match.Check();
  hog.Check();
  if (output.empty()) throw InputError("filter: no output folder given");
  if (overlay_every < 0) throw InputError("filter: overlay interval must be >= 0");
  if (detections == DetectionSource::kFile && detections_file.empty())
    throw InputError("filter: no detections file given");
}

namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

nlohmann::json ConfusionJson(const Confusion& c) {
  return {{"tp", c.tp}, {"fp", c.fp}, {"fn", c.fn}, {"tn", c.tn},
          {"precision", c.Precision()}, {"recall", c.Recall()}, {"f1", c.F1()}};
}

}  // namespace

SequenceFilterResult FilterSequence(const TumDataset& dataset, const SequenceFilterOptions& options,
                                    const std::function<void(int)>& progress, const std::atomic<bool>* cancel) {
  options.Check();
  std::error_code ec;
  OutputFolder folder(options.output, options.force);
  const std::filesystem::path& partial = folder.path();
  folder.Subfolder("overlays");

  SequenceFilterResult result;
  const DetectionProvider boxes(dataset, options.detections, options.detections_file, options.hog);
  result.detections = boxes.description();
  const GroundTruthMasks ground_truth(dataset);
  result.has_ground_truth = ground_truth.available();
  const std::vector<bool>& dynamic_ids = ground_truth.dynamic_ids();
  if (options.filter.variant == Variant::kOracle && !result.has_ground_truth)
    throw InputError(dataset.root().string() + ": the oracle variant needs the simulator's moving masks (moving/)");

  std::ofstream frames_csv(partial / "frames.csv");
  frames_csv << "timestamp,keypoints,matches,removed,theta,degeneracy,boxes,tp,fp,fn,tn\n";
  std::ofstream csv(partial / "features.csv");
  csv << "timestamp,x,y,octave,label,reason,distance,in_box,matched,truth_moving,truth_dynamic_instance\n";
  const OrbExtractor orb(options.orb);
  const DynamicFilter filter(options.filter);
  Features previous;
  double ms_orb = 0, ms_match = 0, ms_filter = 0;
  for (size_t k = 0; k < dataset.size(); ++k) {
    if (cancel && cancel->load()) throw InputError("interrupted: " + options.output.string() + " was not written");
    const double stamp = dataset.stamp(k);
    const RgbdFrame frame = dataset.LoadFrame(k);
    const std::string name = std::filesystem::path(dataset.rgb()[dataset.frames()[k].first].path).filename().string();
    cv::Mat moving, instance;
    if (result.has_ground_truth) ground_truth.Load(k, frame.color.size(), &moving, &instance);
    const std::vector<Detection> detections = boxes.At(stamp, frame.color);

    const auto t0 = Clock::now();
    Features current = orb.Extract(frame.color);
    const auto t1 = Clock::now();
    const std::vector<cv::DMatch> matches =
        k > 0 ? MatchFeatures(previous, current, options.match) : std::vector<cv::DMatch>{};
    const auto t2 = Clock::now();
    FilterInput input;
    input.current = &current.keypoints;
    input.previous = k > 0 ? &previous.keypoints : nullptr;
    input.matches = &matches;
    input.detections = &detections;
    input.moving_mask = result.has_ground_truth ? &moving : nullptr;
    const FilterReport report = filter.Run(input);
    const auto t3 = Clock::now();
    ms_orb += Ms(t0, t1), ms_match += Ms(t1, t2), ms_filter += Ms(t2, t3);

    std::vector<KeypointTruth> truth;
    Evaluation frame_evaluation;
    if (result.has_ground_truth) {
      truth = TruthAt(current.keypoints, moving, instance, dynamic_ids);
      frame_evaluation = Evaluate(report, truth);
      result.total.Add(frame_evaluation);
    }
    frames_csv << FormatStamp(stamp) << "," << current.keypoints.size() << "," << report.matches << ","
               << report.dynamic_count << "," << report.theta << "," << DegeneracyName(report.degeneracy) << ","
               << detections.size() << ",";
    if (result.has_ground_truth) {
      const Confusion& c = frame_evaluation.moving;
      frames_csv << c.tp << "," << c.fp << "," << c.fn << "," << c.tn << "\n";
    } else {
      frames_csv << ",,,\n";
    }
    result.degenerate[static_cast<int>(report.degeneracy)] += 1;
    result.keypoints += static_cast<long>(current.keypoints.size());
    result.removed += report.dynamic_count;
    char row[256];
    for (size_t i = 0; i < current.keypoints.size(); ++i) {
      const KeypointDecision& d = report.keypoints[i];
      const cv::KeyPoint& p = current.keypoints[i];
      std::snprintf(row, sizeof(row), "%s,%.2f,%.2f,%d,%s,%s,%.4f,%d,%d,", FormatStamp(stamp).c_str(), p.pt.x, p.pt.y,
                    p.octave, d.label == Label::kDynamic ? "dynamic" : "static", ReasonName(d.reason), d.distance,
                    d.in_box ? 1 : 0, d.previous >= 0 ? 1 : 0);
      csv << row;
      if (result.has_ground_truth) csv << (truth[i].moving ? 1 : 0) << "," << (truth[i].dynamic_instance ? 1 : 0);
      else csv << ",";
      csv << "\n";
    }
    if (options.overlay_every > 0 && k % static_cast<size_t>(options.overlay_every) == 0)
      DrawFilterOverlay(frame.color, current.keypoints, report, result.has_ground_truth ? &truth : nullptr, detections,
                  partial / "overlays" / name);
    previous = std::move(current);
    ++result.frames;
    if (progress) progress(result.frames);
  }
  csv.close();
  frames_csv.close();
  if (!csv || !frames_csv)
    throw InputError(partial.string() + ": writing the CSV files failed: " + WriteFailureReason(partial / "features.csv"));
  const double n = std::max(1, result.frames);
  result.ms_orb = ms_orb / n, result.ms_match = ms_match / n, result.ms_filter = ms_filter / n;

  nlohmann::json metrics = {
      {"variant", VariantName(options.filter.variant)},
      {"frames", result.frames},
      {"detections", result.detections},
      {"ground_truth", result.has_ground_truth},
      {"theta", options.filter.fixed_theta ? nlohmann::json(*options.filter.fixed_theta) : nlohmann::json("mean")},
      {"keypoints", result.keypoints},
      {"removed", result.removed},
      {"degenerate_frames",
       {{"too_few_matches", result.degenerate[1]}, {"rank_deficient_f", result.degenerate[2]},
        {"homography", result.degenerate[3]}}},
      {"ms_per_frame", {{"orb", result.ms_orb}, {"match", result.ms_match}, {"filter", result.ms_filter}}},
  };
  if (result.has_ground_truth) {
    const Confusion& c = result.total.moving;
    metrics.update(nlohmann::json{{"tp", c.tp}, {"fp", c.fp}, {"fn", c.fn}, {"tn", c.tn},
                                  {"precision", c.Precision()}, {"recall", c.Recall()}, {"f1", c.F1()},
                                  {"static_kept", result.total.StaticKept()},
                                  {"static_in_box_kept", result.total.StaticInBoxKept()},
                                  {"against_dynamic_instances", ConfusionJson(result.total.dynamic_instance)}});
  }
  WriteTextFileAtomic(partial / "metrics.json", metrics.dump(2) + "\n");
  folder.Commit();
  return result;
}

}  // namespace doe::filter
