#include "slam/sequence_tracker.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <regex>
#include <system_error>

#include <nlohmann/json.hpp>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/camera_yaml.h"
#include "core/error.h"
#include "core/output_folder.h"
#include "core/text.h"
#include "filter/overlay.h"
#include "slam/opencv_odometry.h"

namespace doe::slam {

TrackerKind TrackerKindFromName(const std::string& name) {
  if (name == "doe") return TrackerKind::kDoe;
  if (name == "opencv-rgbd") return TrackerKind::kOpencvRgbd;
  throw InputError("unknown tracker '" + name + "' (known: doe, opencv-rgbd)");
}

const char* TrackerKindName(TrackerKind kind) { return kind == TrackerKind::kDoe ? "doe" : "opencv-rgbd"; }

void SequenceTrackOptions::Check() const {
  filter.Check();
  orb.Check();
  match.Check();
  hog.Check();
  tracker.Check();
  if (output.empty()) throw InputError("track: no output folder given");
  if (max_frames < 0) throw InputError("track: max_frames must be >= 0, got " + std::to_string(max_frames));
  if (depth_scale && !(*depth_scale > 0)) throw InputError("track: depth scale must be > 0");
  if (camera) camera->Check();
  if (kind == TrackerKind::kOpencvRgbd && filter.variant != filter::Variant::kNone &&
      filter.variant != filter::Variant::kSemantic && filter.variant != filter::Variant::kOracle)
    throw InputError(std::string("track: the opencv-rgbd tracker is dense and has no keypoints for the '") +
                     filter::VariantName(filter.variant) +
                     "' variant to judge; it runs with none, semantic (boxes masked) or oracle (moving pixels masked)");
}

PinholeCamera CameraForDataset(const TumDataset& dataset, const std::optional<PinholeCamera>& given,
                               std::string* source, double* depth_scale) {
  *depth_scale = kTumDepthScale;
  if (given) {
    *source = "given";
    return *given;
  }
  std::error_code ec;
  const auto yaml = dataset.root() / "camera.yaml";
  if (std::filesystem::exists(yaml, ec)) {
    const CameraSettings settings = ReadCameraYaml(yaml);
    *source = yaml.string();
    *depth_scale = settings.depth_scale;
    return settings.camera;
  }
  std::smatch m;
  const std::string name = std::filesystem::absolute(dataset.root()).lexically_normal().string();
  if (std::regex_search(name, m, std::regex("freiburg([123])"))) {
    *source = "TUM fr" + m[1].str() + " preset (from the folder name)";
    return *PinholeCamera::Preset("fr" + m[1].str());
  }
  throw InputError(dataset.root().string() +
                   ": no camera.yaml and no freiburg1/2/3 in the folder name; give the camera with "
                   "--camera fr1|fr2|fr3|FILE.yaml");
}

namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

nlohmann::json StatsJson(const ErrorStats& s) {
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"std", s.std},
          {"min", s.min},   {"max", s.max},   {"count", s.count}};
}

// ORB (as ORB-SLAM) maps a level's keypoint to level 0 by x * s, but with the pixel-centre convention
// of the pyramid's resizing the point is at (x + 0.5) s - 0.5: coarse-level keypoints sit up to
// 0.5 (s - 1) px too far up and left (1.3 px at level 7). The shift is harmless for matching, but it
// biases the geometry when a corner changes level as the camera approaches or recedes (measured here:
// a 2 % scale error of the trajectory at 320x240). The tracker gets the corrected positions.
std::vector<cv::KeyPoint> PixelCentred(std::vector<cv::KeyPoint> keypoints, double scale_factor) {
  for (cv::KeyPoint& k : keypoints) {
    const float s = static_cast<float>(std::pow(scale_factor, k.octave));
    k.pt += cv::Point2f(0.5f * (s - 1), 0.5f * (s - 1));
  }
  return keypoints;
}

// Keypoint positions without lens distortion, for the tracker's pinhole model.
std::vector<cv::KeyPoint> Undistorted(const std::vector<cv::KeyPoint>& keypoints, const PinholeCamera& camera) {
  if (camera.distortion.IsZero() || keypoints.empty()) return keypoints;
  std::vector<cv::Point2f> in, out;
  for (const auto& k : keypoints) in.push_back(k.pt);
  cv::undistortPoints(in, out, camera.CameraMatrixCv(), camera.DistortionCv(), cv::noArray(), camera.CameraMatrixCv());
  std::vector<cv::KeyPoint> result = keypoints;
  for (size_t i = 0; i < result.size(); ++i) result[i].pt = out[i];
  return result;
}

// The depth of a keypoint, or 0 where its neighbourhood (the keypoint's scale) straddles a depth discontinuity: corners
// lie on object outlines, and there the pixel's depth is as likely the background's as the object's
// (a bias towards larger depths and so a too-large map scale). Such keypoints still constrain the pose
// through their pixel position alone.
float DepthAt(const cv::Mat1f& depth, int x, int y, int radius) {
  const float z = depth(y, x);
  if (!(z > 0)) return 0.0f;
  float lo = z, hi = z;
  for (int dy = -radius; dy <= radius; ++dy)
    for (int dx = -radius; dx <= radius; ++dx) {
      const int xx = std::clamp(x + dx, 0, depth.cols - 1), yy = std::clamp(y + dy, 0, depth.rows - 1);
      const float d = depth(yy, xx);
      if (!(d > 0)) return 0.0f;
      lo = std::min(lo, d), hi = std::max(hi, d);
    }
  return hi - lo <= 0.02f * z ? z : 0.0f;
}

// Pixels the dense baseline may use: not in a box (semantic) or not moving (oracle).
cv::Mat DenseMask(filter::Variant variant, cv::Size size, const std::vector<Detection>& boxes, const cv::Mat& moving,
                  const std::vector<std::string>& classes, double min_confidence) {
  if (variant == filter::Variant::kNone) return {};
  cv::Mat mask(size, CV_8U, cv::Scalar(255));
  if (variant == filter::Variant::kOracle) {
    mask.setTo(0, moving != 0);
    return mask;
  }
  for (const Detection& d : boxes) {
    if (d.confidence < min_confidence || std::find(classes.begin(), classes.end(), d.class_name) == classes.end()) continue;
    const cv::Rect r(cv::Point(static_cast<int>(std::floor(d.box.x)), static_cast<int>(std::floor(d.box.y))),
                     cv::Point(static_cast<int>(std::ceil(d.box.x + d.box.width)),
                               static_cast<int>(std::ceil(d.box.y + d.box.height))));
    mask(r & cv::Rect(cv::Point(0, 0), size)).setTo(0);
  }
  return mask;
}

}  // namespace

TrackerFrame MakeTrackerFrame(double stamp, const filter::Features& features, const filter::FilterReport& report,
                              const cv::Mat1f& depth, const PinholeCamera& camera, double scale_factor) {
  TrackerFrame tf;
  tf.stamp = stamp;
  tf.keypoints = Undistorted(PixelCentred(features.keypoints, scale_factor), camera);
  tf.descriptors = features.descriptors;
  const size_t n = features.keypoints.size();
  tf.depth.resize(n);
  tf.usable.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const cv::Point2f& p = features.keypoints[i].pt;
    const int x = std::clamp(static_cast<int>(std::lround(p.x)), 0, depth.cols - 1);
    const int y = std::clamp(static_cast<int>(std::lround(p.y)), 0, depth.rows - 1);
    const int radius = std::max(1, static_cast<int>(std::lround(std::pow(scale_factor, features.keypoints[i].octave))));
    tf.depth[i] = DepthAt(depth, x, y, radius);
    tf.usable[i] = report.keypoints[i].label == filter::Label::kStatic ? 1 : 0;
  }
  return tf;
}

namespace {

// One variant's filter, tracker and outputs over a sequence.
struct VariantState {
  VariantState(const SequenceTrackOptions& options, const VariantRun& run, const PinholeCamera& camera)
      : folder(run.output, options.force), filter([&] {
          filter::FilterOptions f = options.filter;
          f.variant = run.variant;
          return f;
        }()),
        tracker([&] {
          PinholeCamera pinhole = camera;
          pinhole.distortion = {};
          return pinhole;
        }(), options.tracker) {
    result.variant = run.variant;
    result.output = run.output;
    if (options.kind == TrackerKind::kOpencvRgbd) dense.emplace(camera);
    if (options.overlay_every > 0) folder.Subfolder("overlays");
    csv.open(folder.path() / "frames.csv");
    csv << "timestamp,status,usable,removed,matches,inliers,keyframe,tp,fp,fn,tn\n";
  }
  OutputFolder folder;
  filter::DynamicFilter filter;
  Tracker tracker;
  std::optional<OpencvRgbdOdometry> dense;
  std::ofstream csv;
  Trajectory trajectory;
  SequenceTrackResult result;
  double ms_filter = 0, ms_track = 0;
};

// What every variant shares in one frame.
struct SharedFrame {
  size_t index = 0;
  double stamp = 0;
  RgbdFrame frame;
  cv::Mat moving, instance;
  std::vector<Detection> detections;
  const filter::Features* current = nullptr;
  const filter::Features* previous = nullptr;  // null for the first frame
  const std::vector<cv::DMatch>* matches = nullptr;
  std::vector<filter::KeypointTruth> truth;    // with ground-truth masks
  std::string name;                            // image file name (overlays)
};

void StepVariant(VariantState& v, const SequenceTrackOptions& options, const PinholeCamera& camera,
                 const SharedFrame& s, bool has_masks) {
  TrackResult r;
  filter::Evaluation evaluation;
  int usable = 0, removed = 0;
  if (v.dense) {
    const cv::Mat mask = DenseMask(v.result.variant, s.frame.color.size(), s.detections, s.moving,
                                   options.filter.dynamic_classes, options.filter.min_confidence);
    const auto t0 = Clock::now();
    r = v.dense->Track(s.frame.color, s.frame.depth, mask);
    v.ms_track += Ms(t0, Clock::now());
  } else {
    const auto t0 = Clock::now();
    filter::FilterInput input;
    input.current = &s.current->keypoints;
    input.previous = s.previous ? &s.previous->keypoints : nullptr;
    input.matches = s.matches;
    input.detections = &s.detections;
    input.moving_mask = has_masks ? &s.moving : nullptr;
    const filter::FilterReport report = v.filter.Run(input);
    const auto t1 = Clock::now();
    const TrackerFrame tf = MakeTrackerFrame(s.stamp, *s.current, report, s.frame.depth, camera, options.orb.scale_factor);
    for (uint8_t u : tf.usable) usable += u;
    removed = report.dynamic_count;
    r = v.tracker.Track(tf);
    v.ms_filter += Ms(t0, t1), v.ms_track += Ms(t1, Clock::now());
    if (has_masks) {
      evaluation = filter::Evaluate(report, s.truth);
      v.result.filter_total.Add(evaluation);
    }
    v.result.keypoints += static_cast<long>(s.current->keypoints.size());
    v.result.removed += removed;
    if (options.overlay_every > 0 && s.index % static_cast<size_t>(options.overlay_every) == 0)
      filter::DrawFilterOverlay(s.frame.color, s.current->keypoints, report, has_masks ? &s.truth : nullptr,
                                s.detections, v.folder.path() / "overlays" / s.name);
  }
  v.trajectory.Add(s.stamp, r.world_from_camera);
  v.result.status[static_cast<int>(r.status)] += 1;
  v.result.keyframes += r.keyframe ? 1 : 0;
  v.csv << FormatStamp(s.stamp) << "," << TrackStatusName(r.status) << "," << usable << "," << removed << ","
        << r.matches << "," << r.inliers << "," << (r.keyframe ? 1 : 0) << ",";
  if (has_masks && !v.dense) {
    const filter::Confusion& c = evaluation.moving;
    v.csv << c.tp << "," << c.fp << "," << c.fn << "," << c.tn << "\n";
  } else {
    v.csv << ",,,\n";
  }
  ++v.result.frames;
}

void FinishVariant(VariantState& v, const TumDataset& dataset, const SequenceTrackOptions& options,
                   double ms_shared_orb, double ms_shared_match, double ms_shared_io) {
  SequenceTrackResult& result = v.result;
  v.csv.close();
  if (!v.csv)
    throw InputError((v.folder.path() / "frames.csv").string() + ": write failed: " +
                     WriteFailureReason(v.folder.path() / "frames.csv"));
  const double n = std::max(1, result.frames);
  result.ms_orb = ms_shared_orb, result.ms_match = ms_shared_match;
  result.ms_filter = v.ms_filter / n, result.ms_track = v.ms_track / n;
  result.ms_total = ms_shared_io + result.ms_orb + result.ms_match + result.ms_filter + result.ms_track;
  WriteTumTrajectory(v.folder.path() / "trajectory.txt", v.trajectory,
                     std::string("doe track: tracker ") + TrackerKindName(options.kind) + ", variant " +
                         filter::VariantName(result.variant) + ", world_from_camera");
  if (result.tracked() == 0) {
    // Every pose is the starting one held through lost frames: an ATE of it would be a number about
    // the ground truth's motion, not about tracking.
    result.evaluation_note = "no frame was tracked (all " + std::to_string(result.frames) + " lost): no trajectory error";
  } else if (dataset.groundtruth() && !dataset.groundtruth()->empty()) {
    try {
      result.ate = ComputeAte(*dataset.groundtruth(), v.trajectory);
    } catch (const InputError& e) {
      result.evaluation_note = std::string("ATE: ") + e.what();
    }
    try {
      RpeOptions rpe;
      rpe.delta = 1.0;
      rpe.unit = DeltaUnit::kSeconds;
      result.rpe = ComputeRpe(*dataset.groundtruth(), v.trajectory, rpe);
    } catch (const InputError& e) {
      result.evaluation_note += (result.evaluation_note.empty() ? "" : "; ") + std::string("RPE per 1 s: ") + e.what();
    }
  } else {
    result.evaluation_note = "the dataset has no groundtruth.txt";
  }
  nlohmann::json metrics = {
      {"variant", filter::VariantName(result.variant)},
      {"tracker", TrackerKindName(options.kind)},
      {"dataset", options.dataset_name.empty() ? dataset.root().string() : options.dataset_name.string()},
      {"frames", result.frames},
      {"frames_tracked", result.tracked()},
      {"frames_lost", result.status[static_cast<int>(TrackStatus::kLost)]},
      {"frames_relocalised", result.status[static_cast<int>(TrackStatus::kRelocalised)]},
      {"frames_initialised", result.status[static_cast<int>(TrackStatus::kInitialised)]},
      {"keyframes", result.keyframes},
      {"camera", result.camera_source},
      {"detections", result.detections},
      {"ms_per_frame",
       {{"orb", result.ms_orb}, {"match", result.ms_match}, {"filter", result.ms_orb + result.ms_match + result.ms_filter},
        {"dynamic_filter", result.ms_filter}, {"track", result.ms_track}, {"total", result.ms_total}}},
  };
  if (result.ate) {
    metrics["ate"] = StatsJson(result.ate->stats);
    metrics["ate"]["alignment"] = "se3";
  }
  if (result.rpe)
    metrics["rpe"] = {{"delta", 1.0}, {"unit", "s"}, {"translation", StatsJson(result.rpe->translation)},
                      {"rotation_deg", StatsJson(result.rpe->rotation_deg)}};
  if (!result.evaluation_note.empty()) metrics["evaluation_note"] = result.evaluation_note;
  if (result.has_ground_truth_masks && !v.dense) {
    const filter::Confusion& c = result.filter_total.moving;
    metrics["filter"] = {{"tp", c.tp}, {"fp", c.fp}, {"fn", c.fn}, {"tn", c.tn}, {"precision", c.Precision()},
                         {"recall", c.Recall()}, {"f1", c.F1()}, {"static_kept", result.filter_total.StaticKept()},
                         {"static_in_box_kept", result.filter_total.StaticInBoxKept()},
                         {"keypoints", result.keypoints}, {"removed", result.removed}};
  }
  WriteTextFileAtomic(v.folder.path() / "metrics.json", metrics.dump(2) + "\n");
}

}  // namespace

std::vector<SequenceTrackResult> TrackSequenceVariants(const TumDataset& dataset, const SequenceTrackOptions& options,
                                                       const std::vector<VariantRun>& runs,
                                                       const std::function<void(int)>& progress,
                                                       const std::atomic<bool>* cancel) {
  if (runs.empty()) throw InputError("track: no variants to run");
  if (options.threads < 1) throw InputError("track: threads must be >= 1, got " + std::to_string(options.threads));
  for (const VariantRun& run : runs) {
    SequenceTrackOptions check = options;
    check.filter.variant = run.variant;
    check.output = run.output;
    check.Check();
  }
  std::string camera_source;
  double yaml_depth_scale = kTumDepthScale;
  const PinholeCamera camera = CameraForDataset(dataset, options.camera, &camera_source, &yaml_depth_scale);
  const double depth_scale = options.depth_scale.value_or(yaml_depth_scale);
  if (dataset.size() == 0) throw InputError(dataset.root().string() + ": the dataset has no frames");
  const size_t frames = options.max_frames > 0 ? std::min<size_t>(dataset.size(), static_cast<size_t>(options.max_frames))
                                               : dataset.size();
  {
    const RgbdFrame first = dataset.LoadFrame(0, depth_scale);
    if (first.color.cols != camera.width || first.color.rows != camera.height)
      throw InputError(camera_source + ": the camera is " + std::to_string(camera.width) + "x" +
                       std::to_string(camera.height) + " but the images of " + dataset.root().string() + " are " +
                       std::to_string(first.color.cols) + "x" + std::to_string(first.color.rows));
    if (cv::countNonZero(first.depth > 0) == 0)
      throw InputError(dataset.root().string() + ": the first depth image has no valid pixel (is depth missing?)");
  }
  const filter::DetectionProvider boxes(dataset, options.detections, options.detections_file, options.hog);
  const filter::GroundTruthMasks ground_truth(dataset);
  const bool has_masks = ground_truth.available();
  for (const VariantRun& run : runs)
    if (run.variant == filter::Variant::kOracle && !has_masks)
      throw InputError(dataset.root().string() + ": the oracle variant needs the simulator's moving masks (moving/)");

  std::vector<std::unique_ptr<VariantState>> states;
  // Paths inside the dataset folder, named as options.dataset_name says.
  const auto named = [&](const std::string& s) {
    const std::string root = dataset.root().string();
    if (options.dataset_name.empty() || s.compare(0, root.size(), root) != 0) return s;
    return options.dataset_name.string() + s.substr(root.size());
  };
  for (const VariantRun& run : runs) {
    states.push_back(std::make_unique<VariantState>(options, run, camera));
    states.back()->result.camera_source = named(camera_source);
    states.back()->result.detections = named(boxes.description());
    states.back()->result.has_ground_truth_masks = has_masks;
  }
  const bool need_features = options.kind == TrackerKind::kDoe;
  const filter::OrbExtractor orb(options.orb);
  filter::Features previous, current;
  double ms_orb = 0, ms_match = 0, ms_io = 0;
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(options.threads));
  for (size_t k = 0; k < frames; ++k) {
    if (cancel && cancel->load())
      throw InputError("interrupted: " + runs.front().output.string() + (runs.size() > 1 ? " and the others" : "") +
                       " not written");
    SharedFrame s;
    s.index = k;
    s.stamp = dataset.stamp(k);
    const auto t0 = Clock::now();
    s.frame = dataset.LoadFrame(k, depth_scale);
    if (s.frame.color.cols != camera.width || s.frame.color.rows != camera.height)
      throw InputError(dataset.root().string() + ": frame " + FormatStamp(s.stamp) + " has another image size");
    if (has_masks) ground_truth.Load(k, s.frame.color.size(), &s.moving, &s.instance);
    s.detections = boxes.At(s.stamp, s.frame.color);
    s.name = std::filesystem::path(dataset.rgb()[dataset.frames()[k].first].path).filename().string();
    const auto t1 = Clock::now();
    std::vector<cv::DMatch> matches;
    if (need_features) {
      current = orb.Extract(s.frame.color);
      const auto t2 = Clock::now();
      if (k > 0) matches = filter::MatchFeatures(previous, current, options.match);
      const auto t3 = Clock::now();
      ms_orb += Ms(t1, t2), ms_match += Ms(t2, t3);
      s.current = &current;
      s.previous = k > 0 ? &previous : nullptr;
      s.matches = &matches;
      if (has_masks) s.truth = filter::TruthAt(current.keypoints, s.moving, s.instance, ground_truth.dynamic_ids());
    }
    ms_io += Ms(t0, t1);
    tbb::parallel_for(size_t{0}, states.size(), [&](size_t i) { StepVariant(*states[i], options, camera, s, has_masks); });
    if (need_features) std::swap(previous, current);
    if (progress) progress(static_cast<int>(k + 1));
  }
  const double n = std::max<double>(1.0, static_cast<double>(frames));
  std::vector<SequenceTrackResult> results;
  for (auto& v : states) FinishVariant(*v, dataset, options, ms_orb / n, ms_match / n, ms_io / n);
  for (auto& v : states) {
    v->folder.Commit();
    results.push_back(v->result);
  }
  return results;
}

SequenceTrackResult TrackSequence(const TumDataset& dataset, const SequenceTrackOptions& options,
                                  const std::function<void(int)>& progress, const std::atomic<bool>* cancel) {
  return TrackSequenceVariants(dataset, options, {{options.filter.variant, options.output}}, progress, cancel).front();
}

}  // namespace doe::slam
