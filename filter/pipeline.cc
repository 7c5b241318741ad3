#include "filter/pipeline.h"

#include <algorithm>
#include <chrono>

#include <opencv2/calib3d.hpp>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/text.h"

namespace doe::filter {

namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

}  // namespace

void PipelineOptions::Check() const {
  orb.Check();
  match.Check();
  hog.Check();
  if (max_frames < 0) throw InputError("max_frames must be >= 0, got " + std::to_string(max_frames));
  if (!(depth_scale > 0)) throw InputError("depth scale must be > 0, got " + FormatNumber(depth_scale));
  if (threads < 1) throw InputError("threads must be >= 1, got " + std::to_string(threads));
  if (detections == DetectionSource::kFile && detections_file.empty()) throw InputError("no detections file given");
  if (camera) camera->Check();
}

size_t FramesToRun(const TumDataset& dataset, int max_frames) {
  return max_frames > 0 ? std::min(dataset.size(), static_cast<size_t>(max_frames)) : dataset.size();
}

void Undistort(Features& features, const PinholeCamera& camera) {
  features.undistorted.clear();
  if (camera.distortion.IsZero() || features.keypoints.empty()) return;
  std::vector<cv::Point2f> in;
  in.reserve(features.keypoints.size());
  for (const cv::KeyPoint& k : features.keypoints) in.push_back(k.pt);
  cv::undistortPoints(in, features.undistorted, camera.CameraMatrixCv(), camera.DistortionCv(), cv::noArray(),
                      camera.CameraMatrixCv());
}

SequencePipeline::SequencePipeline(const TumDataset& dataset, PipelineOptions options)
    : dataset_(dataset),
      options_((options.Check(), std::move(options))),
      boxes_(dataset, options_.detections, options_.detections_file, options_.hog),
      ground_truth_(dataset) {
  if (dataset.size() == 0) throw InputError(dataset.root().string() + ": the dataset has no frames");
  frames_ = FramesToRun(dataset, options_.max_frames);
}

void SequencePipeline::LoadInputs(size_t k, PipelineFrame& s) const {
  s.index = k;
  s.stamp = dataset_.stamp(k);
  s.images = dataset_.LoadFrame(k, options_.depth_scale);
  if (options_.camera && (s.images.color.cols != options_.camera->width || s.images.color.rows != options_.camera->height))
    throw InputError(dataset_.root().string() + ": frame " + FormatStamp(s.stamp) + " has another image size");
  s.has_ground_truth = ground_truth_.available();
  if (s.has_ground_truth) {
    ground_truth_.Load(k, s.images.color.size(), &s.moving, &s.instance);
    s.share = FrameShare{{cv::countNonZero(s.moving), static_cast<long>(s.moving.total())}, std::nullopt};
  }
  s.detections = boxes_.At(s.stamp, s.images.color);
  s.name = std::filesystem::path(dataset_.rgb()[dataset_.frames()[k].first].path).filename().string();
}

PipelineTimings SequencePipeline::Run(const std::vector<FrameConsumer*>& consumers,
                                      const std::function<void(int)>& progress, const std::atomic<bool>* cancel,
                                      const std::string& what) {
  const OrbExtractor orb(options_.orb);
  Features previous, current;
  PipelineTimings t;
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(options_.threads));
  for (size_t k = 0; k < frames_; ++k) {
    if (cancel && cancel->load()) throw InputError("interrupted: " + what + " not written");
    PipelineFrame s;
    const auto t0 = Clock::now();
    LoadInputs(k, s);
    const auto t1 = Clock::now();
    std::vector<cv::DMatch> matches;
    if (options_.features) {
      current = orb.Extract(s.images.color);
      if (options_.camera) Undistort(current, *options_.camera);
      const auto t2 = Clock::now();
      if (k > 0) matches = MatchFeatures(previous, current, options_.match);
      const auto t3 = Clock::now();
      t.orb += Ms(t1, t2), t.match += Ms(t2, t3);
      s.current = &current;
      s.previous = k > 0 ? &previous : nullptr;
      s.matches = &matches;
      if (s.has_ground_truth) {
        s.truth = TruthAt(current.keypoints, s.moving, s.instance, ground_truth_.dynamic_ids());
        const long moving =
            std::count_if(s.truth.begin(), s.truth.end(), [](const KeypointTruth& truth) { return truth.moving; });
        s.share->keypoints = ShareCount{moving, static_cast<long>(s.truth.size())};
      }
      t.io += Ms(t3, Clock::now());
    }
    t.io += Ms(t0, t1);
    tbb::parallel_for(size_t{0}, consumers.size(), [&](size_t i) { consumers[i]->Consume(s); });
    if (options_.features) std::swap(previous, current);
    ++t.frames;
    if (progress) progress(t.frames);
  }
  const double n = std::max(1, t.frames);
  t.io /= n, t.orb /= n, t.match /= n;
  return t;
}

}  // namespace doe::filter
