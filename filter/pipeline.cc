#include "filter/pipeline.h"

#include <algorithm>
#include <chrono>
#include <exception>
#include <memory>

#include <opencv2/calib3d.hpp>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>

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

namespace {

// One frame in flight: its inputs and features, read and extracted ahead of the frame being consumed,
// with the time each took, or the error its reading raised (raised again when the frame's turn comes,
// so that the error reported is the earliest frame's whatever the thread count).
struct FrameInFlight {
  size_t index = 0;
  PipelineFrame frame;
  Features features;
  double io_ms = 0, orb_ms = 0;
  std::exception_ptr error;
};

}  // namespace

PipelineTimings SequencePipeline::Run(const std::vector<FrameConsumer*>& consumers,
                                      const std::function<void(int)>& progress, const std::atomic<bool>* cancel,
                                      const std::string& what) {
  const OrbExtractor orb(options_.orb);
  Features previous;
  PipelineTimings t;
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(options_.threads));
  // Three stages: frames handed out in order; read and ORB-extracted in parallel, up to `tokens`
  // frames ahead (bounded memory); matched and consumed in order. Everything a frame's consumers see
  // is computed from that frame and its predecessor alone, so the results do not depend on the
  // thread count or on how far ahead the reading runs.
  // The frames in flight are owned here, in a ring of `tokens` slots: TBB does not destroy the tokens
  // of a cancelled pipeline (an error), so they are plain pointers. Frame k takes slot k % tokens,
  // whose previous frame, k - tokens, has left the last stage: frames leave it in order, and at most
  // `tokens` are in flight.
  const size_t tokens = static_cast<size_t>(options_.threads) + 2;
  std::vector<std::unique_ptr<FrameInFlight>> ring(tokens);
  size_t next = 0;
  using Item = FrameInFlight*;
  auto hand_out = [&](tbb::flow_control& control) -> Item {
    if (next >= frames_) {
      control.stop();
      return nullptr;
    }
    std::unique_ptr<FrameInFlight>& slot = ring[next % tokens];
    slot = std::make_unique<FrameInFlight>();
    slot->index = next++;
    return slot.get();
  };
  auto read = [&](Item item) -> Item {
    try {
      const auto t0 = Clock::now();
      LoadInputs(item->index, item->frame);
      const auto t1 = Clock::now();
      if (options_.features) {
        item->features = orb.Extract(item->frame.images.color);
        if (options_.camera) Undistort(item->features, *options_.camera);
      }
      item->io_ms = Ms(t0, t1), item->orb_ms = Ms(t1, Clock::now());
    } catch (...) {
      item->error = std::current_exception();
    }
    return item;
  };
  auto consume = [&](Item item) {
    if (cancel && cancel->load()) throw InputError("interrupted: " + what + " not written");
    if (item->error) std::rethrow_exception(item->error);
    PipelineFrame& s = item->frame;
    Features& current = item->features;
    const size_t k = item->index;
    const auto t2 = Clock::now();
    std::vector<cv::DMatch> matches;
    if (options_.features) {
      if (k > 0) matches = MatchFeatures(previous, current, options_.match);
      const auto t3 = Clock::now();
      t.match += Ms(t2, t3);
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
    t.io += item->io_ms, t.orb += item->orb_ms;
    tbb::parallel_for(size_t{0}, consumers.size(), [&](size_t i) { consumers[i]->Consume(s); });
    if (options_.features) previous = std::move(current);
    ++t.frames;
    if (progress) progress(t.frames);
  };
  tbb::parallel_pipeline(tokens, tbb::make_filter<void, Item>(tbb::filter_mode::serial_in_order, hand_out) &
                                     tbb::make_filter<Item, Item>(tbb::filter_mode::parallel, read) &
                                     tbb::make_filter<Item, void>(tbb::filter_mode::serial_in_order, consume));
  const double n = std::max(1, t.frames);
  t.io /= n, t.orb /= n, t.match /= n;
  return t;
}

}  // namespace doe::filter
