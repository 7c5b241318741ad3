#include "slam/sequence_runner.h"

#include <chrono>
#include <fstream>
#include <memory>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/dataset_camera.h"
#include "core/error.h"
#include "core/output_folder.h"
#include "core/text.h"
#include "filter/variant_filter.h"
#include "slam/opencv_odometry.h"

namespace doe::slam {

void SequenceOptions::Check(filter::Variant variant) const {
  filter.Check();
  pipeline.Check();
  tracker.Check();
  if (depth_scale && !(*depth_scale > 0)) throw InputError("track: depth scale must be > 0");
  if (camera) camera->Check();
  if (overlay_every < 0) throw InputError("overlay interval must be >= 0, got " + std::to_string(overlay_every));
  if (threads < 1) throw InputError("track: threads must be >= 1, got " + std::to_string(threads));
  if (kind == TrackerKind::kOpencvRgbd && variant != filter::Variant::kNone && variant != filter::Variant::kSemantic &&
      variant != filter::Variant::kOracle)
    throw InputError(std::string("track: the opencv-rgbd tracker is dense and has no keypoints for the '") +
                     filter::VariantName(variant) +
                     "' variant to judge; it runs with none, semantic (boxes masked) or oracle (moving pixels masked)");
}

namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

// The depth of a keypoint, or 0 where its neighbourhood (the keypoint's scale) straddles a depth
// discontinuity: corners lie on object outlines, and there the pixel's depth is as likely the
// background's as the object's (a bias towards larger depths and so a too-large map scale). Such
// keypoints still constrain the pose through their pixel position alone.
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
cv::Mat DenseMask(const filter::FilterOptions& options, const filter::PipelineFrame& s) {
  if (options.variant == filter::Variant::kNone) return {};
  const cv::Size size = s.images.color.size();
  cv::Mat mask(size, CV_8U, cv::Scalar(255));
  if (options.variant == filter::Variant::kOracle) {
    mask.setTo(0, s.moving != 0);
    return mask;
  }
  for (const cv::Rect2d& b : filter::SelectDynamicBoxes(s.detections, options)) {
    const cv::Rect r(cv::Point(static_cast<int>(std::floor(b.x)), static_cast<int>(std::floor(b.y))),
                     cv::Point(static_cast<int>(std::ceil(b.x + b.width)), static_cast<int>(std::ceil(b.y + b.height))));
    mask(r & cv::Rect(cv::Point(0, 0), size)).setTo(0);
  }
  return mask;
}

// What every variant of a run shares beside the pipeline: the camera and how files are named.
struct RunContext {
  const TumDataset* dataset = nullptr;
  const SequenceOptions* options = nullptr;
  PinholeCamera camera;
  bool has_camera = false;  // found (or given); otherwise image coordinates
  std::string camera_source, detections, dataset_name;
  bool has_ground_truth = false;
};

// One variant's filter, tracker and outputs over the sequence.
class VariantConsumer : public filter::FrameConsumer {
 public:
  VariantConsumer(const RunContext& context, const VariantRun& run) : context_(context), folder_(run.output, context.options->force) {
    const SequenceOptions& options = *context.options;
    filter_options_ = options.filter;
    filter_options_.variant = run.variant;
    if (context.has_camera) filter_options_.camera = context.camera;
    if (options.overlay_every > 0) folder_.Subfolder("overlays");
    if (options.kind != TrackerKind::kOpencvRgbd) {
      if (options.features_csv) {
        features_csv_.open(folder_.path() / "features.csv");
        features_csv_ << filter::FeaturesCsvHeader();
      }
      filter_.emplace(filter_options_, filter::VariantFilter::Outputs{folder_.path() / "overlays", options.overlay_every,
                                                                      options.features_csv ? &features_csv_ : nullptr});
    }
    PinholeCamera pinhole = context.camera;
    pinhole.distortion = {};
    if (options.kind == TrackerKind::kDoe) tracker_.emplace(pinhole, options.tracker);
    if (options.kind == TrackerKind::kOpencvRgbd) dense_.emplace(context.camera);
    VariantMetrics& m = result_.metrics;
    m.variant = run.variant;
    m.dataset = context.dataset_name;
    m.camera = context.camera_source;
    m.detections = context.detections;
    m.ground_truth = context.has_ground_truth;
    if (options.kind != TrackerKind::kNone) {
      m.tracking.emplace();
      m.tracking->tracker = options.kind;
    }
    result_.output = run.output;
  }

  void Consume(const filter::PipelineFrame& s) override {
    FrameRow row;
    row.stamp = s.stamp;
    row.share = s.share;
    if (s.share) share_.Add(*s.share);
    if (filter_) {
      filter_->Step(s);
      row.filter = filter_->row();
    }
    if (result_.metrics.tracking) row.track = Track(s);
    result_.frames.push_back(row);
  }

  // Writes the folder's files (not yet committed) and returns the result.
  VariantResult& Finish(const filter::PipelineTimings& shared) {
    VariantMetrics& m = result_.metrics;
    m.frames = shared.frames;
    const double n = std::max(1, shared.frames);
    m.ms_per_frame = {shared.io, shared.orb, shared.match, 0, ms_track_ / n};
    if (m.ground_truth) m.dynamic_share = share_.Summary();
    if (filter_) {
      m.filter = filter_->summary();
      m.ms_per_frame.filter = m.filter->ms_filter / n;
    }
    if (m.tracking) {
      WriteTumTrajectory(folder_.path() / "trajectory.txt", result_.trajectory,
                         std::string("doe track: tracker ") + TrackerKindName(m.tracking->tracker) + ", variant " +
                             filter::VariantName(m.variant) + ", world_from_camera");
      Evaluate();
    }
    if (features_csv_.is_open()) {
      features_csv_.close();
      if (!features_csv_)
        throw InputError((folder_.path() / "features.csv").string() + ": write failed: " +
                         WriteFailureReason(folder_.path() / "features.csv"));
    }
    WriteTextFileAtomic(folder_.path() / "frames.csv", FramesCsv(result_));
    WriteTextFileAtomic(folder_.path() / "metrics.json", MetricsJson(m).dump(2) + "\n");
    return result_;
  }

  void Commit() { folder_.Commit(); }

 private:
  TrackFrameRow Track(const filter::PipelineFrame& s) {
    TrackResult r;
    TrackFrameRow row;
    const auto t0 = Clock::now();
    if (dense_) {
      const cv::Mat mask = DenseMask(filter_options_, s);
      r = dense_->Track(s.images.color, s.images.depth, mask);
    } else {
      const TrackerFrame tf = MakeTrackerFrame(s.stamp, *s.current, filter_->report(), s.images.depth, context_.camera,
                                               context_.options->pipeline.orb.scale_factor);
      for (uint8_t u : tf.usable) row.usable += u;
      r = tracker_->Track(tf);
    }
    ms_track_ += Ms(t0, Clock::now());
    result_.trajectory.Add(s.stamp, r.world_from_camera);
    TrackingMetrics& t = *result_.metrics.tracking;
    t.status[r.status] += 1;
    t.keyframes += r.keyframe ? 1 : 0;
    row.status = r.status;
    row.matches = r.matches;
    row.inliers = r.inliers;
    row.keyframe = r.keyframe;
    return row;
  }

  // ATE and RPE per 1 s against the dataset's ground truth, or the note why there are none.
  void Evaluate() {
    TrackingMetrics& t = *result_.metrics.tracking;
    const std::optional<Trajectory>& gt = context_.dataset->groundtruth();
    if (t.tracked() == 0) {
      // Every pose is the starting one held through lost frames: an ATE of it would be a number about
      // the ground truth's motion, not about tracking.
      t.evaluation_note = "no frame was tracked (all " + std::to_string(result_.metrics.frames) + " lost): no trajectory error";
      return;
    }
    if (!gt || gt->empty()) {
      t.evaluation_note = "the dataset has no groundtruth.txt";
      return;
    }
    try {
      result_.ate = ComputeAte(*gt, result_.trajectory);
      t.ate = result_.ate->stats;
    } catch (const InputError& e) {
      t.evaluation_note = std::string("ATE: ") + e.what();
    }
    try {
      RpeOptions rpe;
      rpe.delta = 1.0;
      rpe.unit = DeltaUnit::kSeconds;
      const RpeResult r = ComputeRpe(*gt, result_.trajectory, rpe);
      t.rpe_translation = r.translation;
      t.rpe_rotation_deg = r.rotation_deg;
    } catch (const InputError& e) {
      t.evaluation_note += (t.evaluation_note.empty() ? "" : "; ") + std::string("RPE per 1 s: ") + e.what();
    }
  }

  const RunContext& context_;
  OutputFolder folder_;
  filter::FilterOptions filter_options_;
  std::ofstream features_csv_;
  std::optional<filter::VariantFilter> filter_;
  std::optional<Tracker> tracker_;
  std::optional<OpencvRgbdOdometry> dense_;
  VariantResult result_;
  DynamicShareAccumulator share_;
  double ms_track_ = 0;
};

// The camera of the run and checks of the first frame a tracker needs.
void ResolveCamera(const TumDataset& dataset, const SequenceOptions& options, bool images_from_files,
                   RunContext& context, double* depth_scale) {
  std::optional<DatasetCamera> camera;
  if (options.kind == TrackerKind::kNone && !options.camera) camera = FindDatasetCamera(dataset);
  else camera = CameraForDataset(dataset, options.camera);
  *depth_scale = options.depth_scale.value_or(camera ? camera->depth_scale : kTumDepthScale);
  if (!camera) {
    context.camera_source = "none (image coordinates)";
    return;
  }
  context.camera = camera->camera;
  context.has_camera = true;
  context.camera_source = camera->source;
  if (options.kind == TrackerKind::kNone || !images_from_files) return;
  const RgbdFrame first = dataset.LoadFrame(0, *depth_scale);
  if (first.color.cols != context.camera.width || first.color.rows != context.camera.height)
    throw InputError(camera->source + ": the camera is " + std::to_string(context.camera.width) + "x" +
                     std::to_string(context.camera.height) + " but the images of " + dataset.root().string() + " are " +
                     std::to_string(first.color.cols) + "x" + std::to_string(first.color.rows));
  if (cv::countNonZero(first.depth > 0) == 0)
    throw InputError(dataset.root().string() + ": the first depth image has no valid pixel (is depth missing?)");
}

}  // namespace

TrackerFrame MakeTrackerFrame(double stamp, const filter::Features& features, const filter::FilterReport& report,
                              const cv::Mat1f& depth, const PinholeCamera& camera, double scale_factor) {
  TrackerFrame tf;
  tf.stamp = stamp;
  DOE_CHECK(features.undistorted.empty() || features.undistorted.size() == features.keypoints.size(),
            "one undistorted position per keypoint");
  DOE_CHECK(features.undistorted.size() == features.keypoints.size() || camera.distortion.IsZero(),
            "a camera with lens distortion needs the keypoints undistorted (filter::Undistort)");
  tf.keypoints = features.keypoints;
  for (size_t i = 0; i < features.undistorted.size(); ++i) tf.keypoints[i].pt = features.undistorted[i];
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

std::vector<VariantResult> RunSequence(const TumDataset& dataset, const SequenceOptions& options,
                                       const std::vector<VariantRun>& runs, const std::function<void(int)>& progress,
                                       const std::atomic<bool>* cancel, filter::FrameSource* source) {
  if (runs.empty()) throw InputError("track: no variants to run");
  for (const VariantRun& run : runs) {
    options.Check(run.variant);
    if (run.output.empty()) throw InputError("no output folder given");
  }
  if (dataset.size() == 0) throw InputError(dataset.root().string() + ": the dataset has no frames");
  RunContext context;
  context.dataset = &dataset;
  context.options = &options;
  filter::PipelineOptions pipeline_options = options.pipeline;
  ResolveCamera(dataset, options, source == nullptr, context, &pipeline_options.depth_scale);
  if (context.camera.width > 0) pipeline_options.camera = context.camera;
  pipeline_options.features = options.kind != TrackerKind::kOpencvRgbd;
  pipeline_options.threads = options.threads;
  filter::SequencePipeline pipeline(dataset, pipeline_options, source);
  context.has_ground_truth = pipeline.has_ground_truth();
  for (const VariantRun& run : runs)
    if (run.variant == filter::Variant::kOracle && !context.has_ground_truth)
      throw InputError(dataset.root().string() + ": the oracle variant needs the simulator's moving masks (moving/)");
  // Paths inside the dataset folder, named as options.dataset_name says.
  const auto named = [&](const std::string& s) {
    const std::string root = dataset.root().string();
    if (options.dataset_name.empty() || s.compare(0, root.size(), root) != 0) return s;
    return options.dataset_name.string() + s.substr(root.size());
  };
  context.dataset_name = named(dataset.root().string());
  context.camera_source = named(context.camera_source);
  context.detections = named(pipeline.detections());

  std::vector<std::unique_ptr<VariantConsumer>> consumers;
  std::vector<filter::FrameConsumer*> pointers;
  for (const VariantRun& run : runs) {
    consumers.push_back(std::make_unique<VariantConsumer>(context, run));
    pointers.push_back(consumers.back().get());
  }
  const filter::PipelineTimings timings =
      pipeline.Run(pointers, progress, cancel, runs.front().output.string() + (runs.size() > 1 ? " and the others" : ""));
  std::vector<VariantResult> results;
  for (auto& c : consumers) results.push_back(c->Finish(timings));
  for (auto& c : consumers) c->Commit();
  return results;
}

}  // namespace doe::slam
