#include "slam/sequence_tracker.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <regex>
#include <system_error>

#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/camera_yaml.h"
#include "core/error.h"
#include "core/output_folder.h"
#include "core/text.h"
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

SequenceTrackResult TrackSequence(const TumDataset& dataset, const SequenceTrackOptions& options,
                                  const std::function<void(int)>& progress, const std::atomic<bool>* cancel) {
  options.Check();
  SequenceTrackResult result;
  double yaml_depth_scale = kTumDepthScale;
  const PinholeCamera camera = CameraForDataset(dataset, options.camera, &result.camera_source, &yaml_depth_scale);
  const double depth_scale = options.depth_scale.value_or(yaml_depth_scale);
  if (dataset.size() == 0) throw InputError(dataset.root().string() + ": the dataset has no frames");
  const size_t frames = options.max_frames > 0 ? std::min<size_t>(dataset.size(), static_cast<size_t>(options.max_frames))
                                               : dataset.size();
  {
    const RgbdFrame first = dataset.LoadFrame(0, depth_scale);
    if (first.color.cols != camera.width || first.color.rows != camera.height)
      throw InputError(result.camera_source + ": the camera is " + std::to_string(camera.width) + "x" +
                       std::to_string(camera.height) + " but the images of " + dataset.root().string() + " are " +
                       std::to_string(first.color.cols) + "x" + std::to_string(first.color.rows));
    if (cv::countNonZero(first.depth > 0) == 0)
      throw InputError(dataset.root().string() + ": the first depth image has no valid pixel (is depth missing?)");
  }

  OutputFolder folder(options.output, options.force);
  const std::filesystem::path& partial = folder.path();
  const filter::DetectionProvider boxes(dataset, options.detections, options.detections_file, options.hog);
  result.detections = boxes.description();
  const filter::GroundTruthMasks ground_truth(dataset);
  result.has_ground_truth_masks = ground_truth.available();
  if (options.filter.variant == filter::Variant::kOracle && !ground_truth.available())
    throw InputError(dataset.root().string() + ": the oracle variant needs the simulator's moving masks (moving/)");

  const filter::OrbExtractor orb(options.orb);
  const filter::DynamicFilter dynamic_filter(options.filter);
  PinholeCamera pinhole = camera;
  pinhole.distortion = {};
  Tracker tracker(pinhole, options.tracker);
  std::optional<OpencvRgbdOdometry> dense;
  if (options.kind == TrackerKind::kOpencvRgbd) dense.emplace(camera);

  std::ofstream csv(partial / "frames.csv");
  csv << "timestamp,status,usable,removed,matches,inliers,keyframe,tp,fp,fn,tn\n";
  Trajectory trajectory;
  filter::Features previous;
  double ms_orb = 0, ms_match = 0, ms_filter = 0, ms_track = 0, ms_total = 0;
  for (size_t k = 0; k < frames; ++k) {
    if (cancel && cancel->load()) throw InputError("interrupted: " + options.output.string() + " was not written");
    const auto t_start = Clock::now();
    const double stamp = dataset.stamp(k);
    const RgbdFrame frame = dataset.LoadFrame(k, depth_scale);
    if (frame.color.cols != camera.width || frame.color.rows != camera.height)
      throw InputError(dataset.root().string() + ": frame " + FormatStamp(stamp) + " has another image size");
    cv::Mat moving, instance;
    if (ground_truth.available()) ground_truth.Load(k, frame.color.size(), &moving, &instance);
    const std::vector<Detection> detections = boxes.At(stamp, frame.color);

    TrackResult r;
    filter::Evaluation evaluation;
    int usable = 0, removed = 0;
    if (dense) {
      const cv::Mat mask = DenseMask(options.filter.variant, frame.color.size(), detections, moving,
                                     options.filter.dynamic_classes, options.filter.min_confidence);
      const auto t0 = Clock::now();
      r = dense->Track(frame.color, frame.depth, mask);
      ms_track += Ms(t0, Clock::now());
    } else {
      const auto t0 = Clock::now();
      filter::Features current = orb.Extract(frame.color);
      const auto t1 = Clock::now();
      const std::vector<cv::DMatch> matches =
          k > 0 ? filter::MatchFeatures(previous, current, options.match) : std::vector<cv::DMatch>{};
      const auto t2 = Clock::now();
      filter::FilterInput input;
      input.current = &current.keypoints;
      input.previous = k > 0 ? &previous.keypoints : nullptr;
      input.matches = &matches;
      input.detections = &detections;
      input.moving_mask = ground_truth.available() ? &moving : nullptr;
      const filter::FilterReport report = dynamic_filter.Run(input);
      const auto t3 = Clock::now();
      TrackerFrame tf;
      tf.stamp = stamp;
      tf.keypoints = Undistorted(PixelCentred(current.keypoints, options.orb.scale_factor), camera);
      tf.descriptors = current.descriptors;
      tf.depth.resize(current.keypoints.size());
      tf.usable.resize(current.keypoints.size());
      for (size_t i = 0; i < current.keypoints.size(); ++i) {
        const cv::Point2f& p = current.keypoints[i].pt;
        const int x = std::clamp(static_cast<int>(std::lround(p.x)), 0, frame.depth.cols - 1);
        const int y = std::clamp(static_cast<int>(std::lround(p.y)), 0, frame.depth.rows - 1);
        const int radius = std::max(1, static_cast<int>(std::lround(std::pow(options.orb.scale_factor, current.keypoints[i].octave))));
        tf.depth[i] = DepthAt(frame.depth, x, y, radius);
        tf.usable[i] = report.keypoints[i].label == filter::Label::kStatic ? 1 : 0;
        usable += tf.usable[i];
      }
      removed = report.dynamic_count;
      r = tracker.Track(tf);
      const auto t4 = Clock::now();
      ms_orb += Ms(t0, t1), ms_match += Ms(t1, t2), ms_filter += Ms(t2, t3), ms_track += Ms(t3, t4);
      if (ground_truth.available()) {
        evaluation = filter::Evaluate(report, filter::TruthAt(current.keypoints, moving, instance, ground_truth.dynamic_ids()));
        result.filter_total.Add(evaluation);
      }
      result.keypoints += static_cast<long>(current.keypoints.size());
      result.removed += removed;
      previous = std::move(current);
    }
    ms_total += Ms(t_start, Clock::now());
    trajectory.Add(stamp, r.world_from_camera);
    result.status[static_cast<int>(r.status)] += 1;
    result.keyframes += r.keyframe ? 1 : 0;
    csv << FormatStamp(stamp) << "," << TrackStatusName(r.status) << "," << usable << "," << removed << ","
        << r.matches << "," << r.inliers << "," << (r.keyframe ? 1 : 0) << ",";
    if (ground_truth.available() && !dense) {
      const filter::Confusion& c = evaluation.moving;
      csv << c.tp << "," << c.fp << "," << c.fn << "," << c.tn << "\n";
    } else {
      csv << ",,,\n";
    }
    ++result.frames;
    if (progress) progress(result.frames);
  }
  csv.close();
  if (!csv) throw InputError(partial.string() + ": writing frames.csv failed (disk full?)");
  const double n = std::max(1, result.frames);
  result.ms_orb = ms_orb / n, result.ms_match = ms_match / n, result.ms_filter = ms_filter / n;
  result.ms_track = ms_track / n, result.ms_total = ms_total / n;
  WriteTumTrajectory(partial / "trajectory.txt", trajectory,
                     std::string("doe track: tracker ") + TrackerKindName(options.kind) + ", variant " +
                         filter::VariantName(options.filter.variant) + ", world_from_camera");

  if (dataset.groundtruth() && !dataset.groundtruth()->empty()) {
    try {
      result.ate = ComputeAte(*dataset.groundtruth(), trajectory);
      RpeOptions rpe;
      rpe.delta = 1.0;
      rpe.unit = DeltaUnit::kSeconds;
      result.rpe = ComputeRpe(*dataset.groundtruth(), trajectory, rpe);
    } catch (const InputError& e) {
      result.evaluation_note = e.what();
    }
  } else {
    result.evaluation_note = "the dataset has no groundtruth.txt";
  }

  nlohmann::json metrics = {
      {"variant", filter::VariantName(options.filter.variant)},
      {"tracker", TrackerKindName(options.kind)},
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
    metrics["rpe"] = {{"delta", 1.0}, {"unit", "s"}, {"translation", StatsJson(result.rpe->translation)},
                      {"rotation_deg", StatsJson(result.rpe->rotation_deg)}};
  } else {
    metrics["evaluation_note"] = result.evaluation_note;
  }
  if (result.has_ground_truth_masks && !dense) {
    const filter::Confusion& c = result.filter_total.moving;
    metrics["filter"] = {{"tp", c.tp}, {"fp", c.fp}, {"fn", c.fn}, {"tn", c.tn}, {"precision", c.Precision()},
                         {"recall", c.Recall()}, {"f1", c.F1()}, {"static_kept", result.filter_total.StaticKept()},
                         {"static_in_box_kept", result.filter_total.StaticInBoxKept()},
                         {"keypoints", result.keypoints}, {"removed", result.removed}};
  }
  WriteTextFileAtomic(partial / "metrics.json", metrics.dump(2) + "\n");
  folder.Commit();
  return result;
}

}  // namespace doe::slam
