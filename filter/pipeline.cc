#include "filter/pipeline.h"

#include <algorithm>
#include <chrono>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>

#include <opencv2/calib3d.hpp>
#include <tbb/global_control.h>
#include <tbb/flow_graph.h>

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

SequencePipeline::SequencePipeline(const TumDataset& dataset, PipelineOptions options, FrameSource* source)
    : dataset_(dataset),
      options_((options.Check(), std::move(options))),
      source_(source),
      source_detections_(source && options_.detections == DetectionSource::kDataset),
      boxes_(dataset, source_detections_ ? DetectionSource::kNone : options_.detections, options_.detections_file,
             options_.hog),
      detections_(source_detections_ ? (dataset.root() / "detections.json").string() : boxes_.description()),
      ground_truth_(dataset) {
  if (dataset.size() == 0) throw InputError(dataset.root().string() + ": the dataset has no frames");
  frames_ = FramesToRun(dataset, options_.max_frames);
}

void SequencePipeline::LoadInputs(size_t k, PipelineFrame& s) const {
  s.images = dataset_.LoadFrame(k, options_.depth_scale);
  CheckImageSize(k, s.images);
  s.has_ground_truth = ground_truth_.available();
  if (s.has_ground_truth) ground_truth_.Load(k, s.images.color.size(), &s.moving, &s.instance);
  s.detections = boxes_.At(dataset_.stamp(k), s.images.color);
  FinishInputs(k, s);
}

void SequencePipeline::LoadFromSource(size_t k, PipelineFrame& s) const {
  SourceFrame in;
  source_->Next(k, &in);
  const std::string what = dataset_.root().string() + ": frame " + FormatStamp(dataset_.stamp(k));
  if (in.color.type() != CV_8UC3 || in.depth.type() != CV_16UC1 || in.depth.size() != in.color.size())
    throw InputError(what + ": the source gave no 8-bit colour and 16-bit depth of one size");
  s.images.timestamp = dataset_.stamp(k);
  s.images.color = in.color.clone();
  s.images.depth = DepthFromPngValues(in.depth, options_.depth_scale);
  CheckImageSize(k, s.images);
  s.has_ground_truth = ground_truth_.available();
  if (s.has_ground_truth) {
    if (in.moving.type() != CV_8UC1 || in.moving.size() != in.color.size() ||
        (!in.instance.empty() && (in.instance.type() != CV_16UC1 || in.instance.size() != in.color.size())))
      throw InputError(what + ": the source gave no 8-bit moving mask and 16-bit instance mask of the image size");
    s.moving = in.moving.clone();
    s.instance = in.instance.clone();
  }
  s.detections = source_detections_ ? std::move(in.detections) : boxes_.At(dataset_.stamp(k), s.images.color);
  FinishInputs(k, s);
}

void SequencePipeline::CheckImageSize(size_t k, const RgbdFrame& images) const {
  if (options_.camera && (images.color.cols != options_.camera->width || images.color.rows != options_.camera->height))
    throw InputError(dataset_.root().string() + ": frame " + FormatStamp(dataset_.stamp(k)) + " has another image size");
}

void SequencePipeline::FinishInputs(size_t k, PipelineFrame& s) const {
  s.index = k;
  s.stamp = dataset_.stamp(k);
  if (s.has_ground_truth)
    s.share = FrameShare{{cv::countNonZero(s.moving), static_cast<long>(s.moving.total())}, std::nullopt};
  s.name = std::filesystem::path(dataset_.rgb()[dataset_.frames()[k].first].path).filename().string();
}

namespace {

// One frame in flight: its inputs and features, read and extracted ahead of the frame being consumed,
// with the time each took, or the error its reading raised (raised again when the frame's turn comes,
// so that the error reported is the earliest frame's whatever the thread count).
struct FrameInFlight {
  size_t index = 0;
  PipelineFrame frame;
  // Shared with the next frame, whose `previous` they are; a consumer may still be at this frame when
  // the next one is matched.
  std::shared_ptr<Features> features;
  std::shared_ptr<const Features> previous;
  std::vector<cv::DMatch> matches;
  double io_ms = 0, orb_ms = 0;
  std::exception_ptr error;
  bool skip = false;               // after an error or an interruption: consumers pass it by
  std::atomic<size_t> remaining{0};  // consumers that have not seen it yet
};

}  // namespace

PipelineTimings SequencePipeline::Run(const std::vector<FrameConsumer*>& consumers,
                                      const std::function<void(int)>& progress, const std::atomic<bool>* cancel,
                                      const std::string& what) {
  namespace flow = tbb::flow;
  const OrbExtractor orb(options_.orb);
  PipelineTimings t;
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(options_.threads));
  // A flow graph: frames handed out in order; read and ORB-extracted in parallel, up to `tokens` frames
  // ahead of the slowest consumer (bounded memory); matched in order; then each consumer takes the
  // frames in order on its own, so a fast consumer does not wait at every frame for the slowest
  // (variants run side by side, not in lockstep). Everything a frame's consumers see is computed from
  // that frame and its predecessor alone, so results do not depend on the thread count or on how far
  // ahead anything runs.
  //
  // The frames in flight are owned here, in a ring of slots; the graph passes plain pointers. The
  // limiter lets at most `tokens` frames past it until their last consumer is done with them, and the
  // input node holds at most one more, so frame k's slot (k % slots, slots = tokens + 1) is free when k
  // is handed out: frames are released in order (every consumer finishes k before k + 1).
  //
  // No exception leaves a node: a bad frame (or an interruption) is marked when it is matched, and from
  // then on nothing more is handed out and every later frame is marked to be passed by (the frames
  // before it are still consumed); a consumer's exception is kept the same way. After the graph has
  // run, the earliest frame's error is raised: every frame before it has been consumed.
  const size_t tokens = 2 * static_cast<size_t>(options_.threads) + 2;
  const size_t slots = tokens + 1;
  std::vector<std::unique_ptr<FrameInFlight>> ring(slots);
  std::atomic<bool> stop{false};
  std::mutex error_mutex;
  std::exception_ptr first_error;
  size_t first_error_frame = std::numeric_limits<size_t>::max();
  const auto keep_error = [&](size_t k, std::exception_ptr e) {
    std::lock_guard<std::mutex> lock(error_mutex);
    if (k < first_error_frame) first_error_frame = k, first_error = std::move(e);
    stop.store(true);
  };
  std::mutex done_mutex;
  int done = 0;

  using Item = FrameInFlight*;
  flow::graph g;
  size_t next = 0;
  bool source_failed = false;
  // A frame source is called here, where frames are handed out one at a time and in order; files are
  // read in the parallel stage below.
  flow::input_node<Item> source(g, [&](tbb::flow_control& control) -> Item {
    if (next >= frames_ || stop.load() || source_failed) {
      control.stop();
      return nullptr;
    }
    std::unique_ptr<FrameInFlight>& slot = ring[next % slots];
    slot = std::make_unique<FrameInFlight>();
    slot->index = next++;
    if (source_) {
      try {
        const auto t0 = Clock::now();
        LoadFromSource(slot->index, slot->frame);
        slot->io_ms = Ms(t0, Clock::now());
      } catch (...) {
        slot->error = std::current_exception();
        source_failed = true;  // nothing more is asked of it
      }
    }
    return slot.get();
  });
  flow::limiter_node<Item> limit(g, tokens);
  const auto release = [&](Item item) {
    if (!item->skip) {
      std::lock_guard<std::mutex> lock(done_mutex);
      ++done;
      if (progress) progress(done);
    }
    limit.decrementer().try_put(flow::continue_msg());
  };
  flow::function_node<Item, Item> read(g, flow::unlimited, [&](Item item) -> Item {
    if (stop.load() || item->error) return item;  // marked skipped in order, below
    try {
      const auto t0 = Clock::now();
      if (!source_) LoadInputs(item->index, item->frame);
      const auto t1 = Clock::now();
      if (options_.features) {
        item->features = std::make_shared<Features>(orb.Extract(item->frame.images.color));
        if (options_.camera) Undistort(*item->features, *options_.camera);
      }
      if (!source_) item->io_ms = Ms(t0, t1);
      item->orb_ms = Ms(t1, Clock::now());
    } catch (...) {
      item->error = std::current_exception();
    }
    return item;
  });
  flow::sequencer_node<Item> in_order(g, [](const Item& item) { return item->index; });
  std::shared_ptr<const Features> previous;
  flow::function_node<Item, Item> match(g, flow::serial, [&](Item item) -> Item {
    item->remaining.store(consumers.size());
    if (stop.load()) {
      item->skip = true;
    } else if (cancel && cancel->load()) {
      item->skip = true;
      keep_error(item->index, std::make_exception_ptr(InputError("interrupted: " + what + " not written")));
    } else if (item->error) {
      item->skip = true;
      keep_error(item->index, item->error);
    } else {
      try {
        PipelineFrame& s = item->frame;
        const size_t k = item->index;
        const auto t2 = Clock::now();
        if (options_.features) {
          if (k > 0) item->matches = MatchFeatures(*previous, *item->features, options_.match);
          const auto t3 = Clock::now();
          t.match += Ms(t2, t3);
          item->previous = k > 0 ? previous : nullptr;
          s.current = item->features.get();
          s.previous = item->previous.get();
          s.matches = &item->matches;
          if (s.has_ground_truth) {
            s.truth = TruthAt(item->features->keypoints, s.moving, s.instance, ground_truth_.dynamic_ids());
            const long moving = std::count_if(s.truth.begin(), s.truth.end(),
                                              [](const KeypointTruth& truth) { return truth.moving; });
            s.share->keypoints = ShareCount{moving, static_cast<long>(s.truth.size())};
          }
          t.io += Ms(t3, Clock::now());
          previous = item->features;
        }
        t.io += item->io_ms, t.orb += item->orb_ms;
        ++t.frames;
      } catch (...) {
        item->skip = true;
        keep_error(item->index, std::current_exception());
      }
    }
    if (consumers.empty()) release(item);
    return item;
  });
  // Each consumer gets the frames through its own sequencer: a serial node does not keep the order
  // of what it puts out (its next body may run on another thread and put frame k + 1 before frame k
  // is put; oneTBB issues 289 and 829), and a consumer must see the frames in order.
  std::vector<std::unique_ptr<flow::sequencer_node<Item>>> reorder;
  std::vector<std::unique_ptr<flow::function_node<Item>>> consume;
  for (FrameConsumer* consumer : consumers) {
    reorder.push_back(std::make_unique<flow::sequencer_node<Item>>(g, [](const Item& item) { return item->index; }));
    consume.push_back(std::make_unique<flow::function_node<Item>>(g, flow::serial, [&, consumer](Item item) {
      if (!item->skip) {
        try {
          consumer->Consume(item->frame);
        } catch (...) {
          keep_error(item->index, std::current_exception());
        }
      }
      if (item->remaining.fetch_sub(1) == 1) release(item);
    }));
  }
  flow::make_edge(source, limit);
  flow::make_edge(limit, read);
  flow::make_edge(read, in_order);
  flow::make_edge(in_order, match);
  for (size_t c = 0; c < consume.size(); ++c) {
    flow::make_edge(match, *reorder[c]);
    flow::make_edge(*reorder[c], *consume[c]);
  }
  source.activate();
  g.wait_for_all();
  if (first_error) std::rethrow_exception(first_error);
  const double n = std::max(1, t.frames);
  t.io /= n, t.orb /= n, t.match /= n;
  return t;
}

}  // namespace doe::filter
