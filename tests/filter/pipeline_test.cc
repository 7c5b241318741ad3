// The per-frame pipeline on a small written dataset: consumers see every frame once, in order, with
// the shared work done; results do not depend on the thread count; keypoints are pixel-centred and,
// for a distorted camera, undistorted; ground truth and boxes reach the consumers.
#include "filter/pipeline.h"

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <fstream>
#include <functional>
#include <mutex>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "filter/variant_filter.h"
#include "tests/core/test_util.h"

namespace doe::filter {
namespace {

// n frames of a textured image shifting 2 px to the right per frame; a moving mask on the right third.
std::filesystem::path WriteSequence(const std::filesystem::path& root, int n, bool masks) {
  cv::Mat big(480, 700, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(big, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(big, big, cv::Size(5, 5), 1.5);
  TumDatasetWriter writer(root);
  for (int i = 0; i < n; ++i) {
    const double stamp = 100.0 + i / 30.0;
    writer.AddFrame(stamp, big(cv::Rect(40 - 2 * i, 0, 640, 480)).clone(), cv::Mat1f(480, 640, 2.0f));
    if (masks) {
      std::filesystem::create_directories(root / "moving");
      std::filesystem::create_directories(root / "mask");
      cv::Mat moving(480, 640, CV_8U, cv::Scalar(0));
      moving(cv::Rect(430, 0, 210, 480)).setTo(255);
      cv::imwrite((root / "moving" / TumDatasetWriter::FileName(stamp)).string(), moving);
      cv::imwrite((root / "mask" / TumDatasetWriter::FileName(stamp)).string(), cv::Mat(480, 640, CV_16U, cv::Scalar(0)));
    }
  }
  writer.Finish(std::nullopt, "pipeline_test");
  if (masks) {
    std::ofstream(root / "instances.json") << R"({"instances": [{"id": 1, "dynamic": true}]})";
  }
  return root;
}

class Recorder : public FrameConsumer {
 public:
  void Consume(const PipelineFrame& f) override {
    std::lock_guard<std::mutex> lock(mutex);
    indices.push_back(f.index);
    keypoints.push_back(f.current ? f.current->keypoints.size() : 0);
    matches.push_back(f.matches ? f.matches->size() : 0);
    previous.push_back(f.previous != nullptr);
    truth_size.push_back(f.truth.size());
    moving_truth.push_back(0);
    for (const KeypointTruth& t : f.truth) moving_truth.back() += t.moving;
    if (f.current) points.push_back(f.current->keypoints);
    undistorted.push_back(f.current ? f.current->undistorted.size() : 0);
    shares.push_back(f.share);
  }
  std::mutex mutex;
  std::vector<std::optional<FrameShare>> shares;
  std::vector<size_t> indices, keypoints, matches, truth_size, moving_truth, undistorted;
  std::vector<bool> previous;
  std::vector<std::vector<cv::KeyPoint>> points;
};

TEST(SequencePipeline, EveryConsumerSeesEveryFrameInOrderWithTheSharedWork) {
  testing::TempDir dir;
  const TumDataset dataset = TumDataset::Open(WriteSequence(dir.path() / "seq", 6, true));
  PipelineOptions options;
  options.threads = 2;
  SequencePipeline pipeline(dataset, options);
  EXPECT_TRUE(pipeline.has_ground_truth());
  EXPECT_EQ(pipeline.frames(), 6u);
  Recorder a, b;
  int progress = 0;
  const PipelineTimings t = pipeline.Run({&a, &b}, [&](int done) { progress = done; });
  EXPECT_EQ(t.frames, 6);
  EXPECT_EQ(progress, 6);
  EXPECT_GT(t.orb, 0);
  for (Recorder* r : {&a, &b}) {
    ASSERT_EQ(r->indices, (std::vector<size_t>{0, 1, 2, 3, 4, 5}));
    EXPECT_FALSE(r->previous[0]);
    EXPECT_EQ(r->matches[0], 0u);
    for (size_t k = 1; k < 6; ++k) {
      EXPECT_TRUE(r->previous[k]);
      EXPECT_GT(r->matches[k], 0.5 * static_cast<double>(r->keypoints[k])) << "a 2 px shift matches well";
    }
    for (size_t k = 0; k < 6; ++k) {
      EXPECT_EQ(r->truth_size[k], r->keypoints[k]);
      EXPECT_GT(r->moving_truth[k], 0u) << "keypoints on the moving third";
      EXPECT_LT(r->moving_truth[k], r->keypoints[k]);
      EXPECT_EQ(r->undistorted[k], 0u) << "no camera: image coordinates";
      // The frame's dynamic share: the mask's right third, and the keypoints whose truth says moving.
      ASSERT_TRUE(r->shares[k]);
      EXPECT_EQ(r->shares[k]->pixels.moving, 210 * 480);
      EXPECT_EQ(r->shares[k]->pixels.total, 640 * 480);
      ASSERT_TRUE(r->shares[k]->keypoints);
      EXPECT_EQ(r->shares[k]->keypoints->moving, static_cast<long>(r->moving_truth[k]));
      EXPECT_EQ(r->shares[k]->keypoints->total, static_cast<long>(r->keypoints[k]));
    }
  }
  EXPECT_EQ(a.keypoints, b.keypoints);
}

// Many small frames without features, so that the graph's nodes do almost nothing and their tasks
// race: every consumer must still see every frame in order (a serial node alone does not keep the
// order of what it puts out; a consumer once saw the last two frames of a run swapped).
TEST(SequencePipeline, ConsumersSeeTheFramesInOrderUnderRacingTasks) {
  testing::TempDir dir;
  TumDatasetWriter writer(dir.path() / "small");
  const int n = 300;
  for (int i = 0; i < n; ++i)
    writer.AddFrame(100.0 + i / 30.0, cv::Mat(24, 32, CV_8UC3, cv::Scalar(i % 256, 0, 0)), cv::Mat1f(24, 32, 2.0f));
  writer.Finish(std::nullopt, "pipeline_test");
  const TumDataset dataset = TumDataset::Open(dir.path() / "small");
  for (int threads : {2, 4}) {
    for (int round = 0; round < 25; ++round) {
      PipelineOptions options;
      options.threads = threads;
      options.features = false;
      SequencePipeline pipeline(dataset, options);
      std::vector<Recorder> recorders(6);
      std::vector<FrameConsumer*> consumers;
      for (Recorder& r : recorders) consumers.push_back(&r);
      pipeline.Run(consumers, nullptr);
      std::vector<size_t> expected(n);
      for (int i = 0; i < n; ++i) expected[static_cast<size_t>(i)] = static_cast<size_t>(i);
      for (const Recorder& r : recorders) ASSERT_EQ(r.indices, expected) << threads << " threads, round " << round;
    }
  }
}

TEST(SequencePipeline, ResultsDoNotDependOnTheThreadCount) {
  testing::TempDir dir;
  const TumDataset dataset = TumDataset::Open(WriteSequence(dir.path() / "seq", 5, true));
  std::vector<std::string> reports;
  for (int threads : {1, 2}) {
    PipelineOptions options;
    options.threads = threads;
    SequencePipeline pipeline(dataset, options);
    FilterOptions doe;
    VariantFilter filter(doe, {});
    struct Adapter : FrameConsumer {
      VariantFilter* filter;
      std::string log;
      void Consume(const PipelineFrame& f) override {
        const FilterReport& r = filter->Step(f);
        log += std::to_string(r.dynamic_count) + "," + std::to_string(r.theta) + ";";
      }
    } adapter;
    adapter.filter = &filter;
    Recorder other;
    pipeline.Run({&adapter, &other});
    reports.push_back(adapter.log);
    ASSERT_TRUE(filter.summary().evaluation);
    EXPECT_EQ(filter.summary().evaluation->moving.tp + filter.summary().evaluation->moving.fn,
              static_cast<long>(other.moving_truth[0] + other.moving_truth[1] + other.moving_truth[2] +
                                other.moving_truth[3] + other.moving_truth[4]));
  }
  EXPECT_EQ(reports[0], reports[1]);
}

TEST(SequencePipeline, KeypointsArePixelCentredAndUndistortedForADistortedCamera) {
  testing::TempDir dir;
  const TumDataset dataset = TumDataset::Open(WriteSequence(dir.path() / "seq", 2, false));
  PipelineOptions options;
  options.camera = *PinholeCamera::Preset("fr1");
  ASSERT_FALSE(options.camera->distortion.IsZero());
  SequencePipeline pipeline(dataset, options);
  EXPECT_FALSE(pipeline.has_ground_truth());
  Recorder r;
  pipeline.Run({&r});
  ASSERT_EQ(r.points.size(), 2u);
  EXPECT_FALSE(r.shares[0]) << "no moving masks: no dynamic share";
  EXPECT_EQ(r.undistorted[0], r.keypoints[0]);
  int coarse = 0;
  for (const cv::KeyPoint& k : r.points[0]) {
    // (x + 0.5) s - 0.5 of a whole pixel x of the keypoint's level.
    const double s = std::pow(1.2, k.octave);
    EXPECT_NEAR((k.pt.x + 0.5) / s - 0.5, std::round((k.pt.x + 0.5) / s - 0.5), 1e-3);
    coarse += k.octave > 0;
  }
  EXPECT_GT(coarse, 100);
}

TEST(SequencePipeline, BadOptionsAndImageSizesAreInputErrors) {
  testing::TempDir dir;
  const TumDataset dataset = TumDataset::Open(WriteSequence(dir.path() / "seq", 2, false));
  PipelineOptions options;
  options.threads = 0;
  EXPECT_THROW(SequencePipeline(dataset, options), InputError);
  options.threads = 1;
  options.camera = PinholeCamera::TumFr3().Resized(320, 240);
  SequencePipeline pipeline(dataset, options);
  Recorder r;
  try {
    pipeline.Run({&r});
    FAIL() << "a camera of another size than the images";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("another image size"), std::string::npos) << e.what();
  }
  std::atomic<bool> cancel{true};
  PipelineOptions plain;
  SequencePipeline stopped(dataset, plain);
  EXPECT_THROW(stopped.Run({&r}, {}, &cancel), InputError);
}

// Frames are read ahead of the one being consumed: with two bad frames, the error is the earlier
// one's and the frames before it were all consumed, whatever the thread count.
TEST(SequencePipeline, TheEarliestBadFrameIsReportedAfterEveryFrameBeforeIt) {
  for (int threads : {1, 2, 4}) {
    testing::TempDir dir;
    const std::filesystem::path root = WriteSequence(dir.path() / "seq", 8, false);
    const TumDataset dataset = TumDataset::Open(root);
    std::ofstream(root / dataset.rgb()[dataset.frames()[6].first].path, std::ios::trunc) << "not a png";
    std::ofstream(root / dataset.rgb()[dataset.frames()[3].first].path, std::ios::trunc) << "not a png";
    PipelineOptions options;
    options.threads = threads;
    SequencePipeline pipeline(dataset, options);
    Recorder recorder;
    try {
      pipeline.Run({&recorder});
      FAIL() << "no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(dataset.rgb()[dataset.frames()[3].first].path), std::string::npos)
          << e.what();
    }
    EXPECT_EQ(recorder.indices, (std::vector<size_t>{0, 1, 2})) << threads << " threads";
  }
}

// Consumers are not in lockstep: one held at frame 0 until another has consumed frame 2 (with the old
// barrier after every frame the second could never get there: the wait would time out).
TEST(SequencePipeline, ConsumersRunAheadOfEachOther) {
  testing::TempDir dir;
  const TumDataset dataset = TumDataset::Open(WriteSequence(dir.path() / "seq", 6, false));
  PipelineOptions options;
  options.threads = 2;
  SequencePipeline pipeline(dataset, options);
  std::mutex mutex;
  std::condition_variable changed;
  int fast_done = -1;
  bool waited_out = false;
  struct Fast : FrameConsumer {
    std::function<void(size_t)> on;
    void Consume(const PipelineFrame& f) override { on(f.index); }
  } fast;
  fast.on = [&](size_t k) {
    std::lock_guard<std::mutex> lock(mutex);
    fast_done = static_cast<int>(k);
    changed.notify_all();
  };
  struct Held : FrameConsumer {
    std::function<void(size_t)> on;
    std::vector<size_t> seen;
    void Consume(const PipelineFrame& f) override {
      on(f.index);
      seen.push_back(f.index);
    }
  } held;
  held.on = [&](size_t k) {
    if (k != 0) return;
    std::unique_lock<std::mutex> lock(mutex);
    waited_out = !changed.wait_for(lock, std::chrono::seconds(20), [&] { return fast_done >= 2; });
  };
  Recorder recorder;
  pipeline.Run({&held, &fast, &recorder});
  EXPECT_FALSE(waited_out) << "the second consumer did not get ahead of the first";
  EXPECT_EQ(held.seen, (std::vector<size_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(recorder.indices, (std::vector<size_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(fast_done, 5);
}

// A consumer's exception is raised by Run, after the frames before it; nothing after the frame that
// raised it is handed out to that consumer.
TEST(SequencePipeline, AConsumersErrorIsRaised) {
  for (int threads : {1, 2}) {
    testing::TempDir dir;
    const TumDataset dataset = TumDataset::Open(WriteSequence(dir.path() / "seq", 8, false));
    PipelineOptions options;
    options.threads = threads;
    SequencePipeline pipeline(dataset, options);
    struct Failing : FrameConsumer {
      std::vector<size_t> seen;
      void Consume(const PipelineFrame& f) override {
        seen.push_back(f.index);
        if (f.index == 4) throw InputError("consumer failed at frame 4");
      }
    } failing;
    Recorder recorder;
    try {
      pipeline.Run({&recorder, &failing});
      FAIL() << "no error";
    } catch (const InputError& e) {
      EXPECT_STREQ(e.what(), "consumer failed at frame 4");
    }
    EXPECT_EQ(failing.seen, (std::vector<size_t>{0, 1, 2, 3, 4})) << threads << " threads";
    ASSERT_GE(recorder.indices.size(), 4u) << threads << " threads";
    for (size_t i = 0; i < recorder.indices.size(); ++i) EXPECT_EQ(recorder.indices[i], i);
  }
}

}  // namespace
}  // namespace doe::filter
