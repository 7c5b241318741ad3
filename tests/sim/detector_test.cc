#include "sim/dataset/detector.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "core/error.h"

namespace doe::sim {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

const cv::Size kImage(640, 480);

// A person of height h (pixels) centred at (cx, cy); its visible part is the top vf of the box.
GroundTruthBox Person(int id, double cx, double cy, double h, double vf, const std::string& cls = "person") {
  GroundTruthBox t;
  t.instance_id = static_cast<uint16_t>(id);
  t.class_name = cls;
  const double w = 0.4 * h;
  t.full_box = cv::Rect2d(cx - w / 2, cy - h / 2, w, h);
  t.visible_fraction = vf;
  if (vf > 0) {
    t.visible_box = cv::Rect2d(t.full_box.x, t.full_box.y, w, vf * h);
    t.visible_pixels = std::max(1, static_cast<int>(0.6 * w * h * vf));
  }
  return t;
}

// The configured miss and threshold model, written out here independently of the library.
double ExpectedReport(const DetectorProfile& p, double h, double vf) {
  auto logistic = [](double x, double c, double s) { return 1.0 / (1.0 + std::exp(-(x - c) / s)); };
  const double q = logistic(vf, p.visible_fraction_50, p.visible_fraction_width) *
                   logistic(h, p.height_50_px, p.height_width_px);
  const double base = p.confidence_at_zero + (p.confidence_at_one - p.confidence_at_zero) * q;
  const double pass =
      0.5 * std::erfc((p.confidence_threshold - base) / (p.confidence_noise * std::sqrt(2.0)));
  return (1 - p.miss_floor) * q * pass;
}

bool Same(const std::vector<Detection>& a, const std::vector<Detection>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].class_name != b[i].class_name || a[i].box != b[i].box || a[i].confidence != b[i].confidence ||
        a[i].instance_id != b[i].instance_id) {
      return false;
    }
  }
  return true;
}

const Detection* Find(const std::vector<Detection>& d, int id) {
  for (const Detection& x : d) {
    if (x.instance_id == id) return &x;
  }
  return nullptr;
}

// Frames of 1-4 people of log-uniform height in [lo, hi] and uniform visible fraction, inside the image.
std::vector<std::vector<GroundTruthBox>> RandomFrames(int frames, double lo, double hi, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<std::vector<GroundTruthBox>> out(frames);
  for (auto& f : out) {
    const int n = 1 + static_cast<int>(u(rng) * 4);
    for (int i = 0; i < n; ++i) {
      const double h = std::exp(std::log(lo) + u(rng) * (std::log(hi) - std::log(lo)));
      const double cx = 0.2 * h + 1 + u(rng) * (kImage.width - 0.4 * h - 2);
      const double cy = 0.5 * h + 1 + u(rng) * (kImage.height - h - 2);
      f.push_back(Person(i + 1, cx, cy, h, u(rng)));
    }
  }
  return out;
}

DetectorProfile NoFalsePositives(DetectorProfile p) {
  p.false_positive_rate = 0;
  return p;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

class TempFile {
 public:
  explicit TempFile(const std::string& content) {
    path_ = std::filesystem::temp_directory_path() /
            ("doe_detector_test_" + std::to_string(getpid()) + "_" + std::to_string(counter_++) + ".json");
    std::ofstream(path_) << content;
  }
  ~TempFile() { std::filesystem::remove(path_); }
  const std::filesystem::path& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  std::filesystem::path path_;
};

// ----------------------------------------------------------------------------------------------------
// Profiles and options

TEST(DetectorProfile, FromNameKnowsYoloTinyAndPerfect) {
  EXPECT_EQ(DetectorProfile::FromName("yolo-tiny").name, "yolo-tiny");
  EXPECT_EQ(DetectorProfile::FromName("perfect").name, "perfect");
  EXPECT_NO_THROW(DetectorProfile::FromName("yolo-tiny").Check());
  EXPECT_NO_THROW(DetectorProfile::FromName("perfect").Check());
  try {
    DetectorProfile::FromName("yolo");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("'yolo'"), HasSubstr("yolo-tiny"), HasSubstr("perfect")));
  }
}

TEST(DetectorProfile, CheckNamesTheBadField) {
  struct Case {
    std::string field;
    void (*change)(DetectorProfile&);
  };
  const std::vector<Case> cases = {
      {"classes", [](DetectorProfile& p) { p.classes.clear(); }},
      {"classes", [](DetectorProfile& p) { p.classes = {""}; }},
      {"miss_floor", [](DetectorProfile& p) { p.miss_floor = 1; }},
      {"miss_floor", [](DetectorProfile& p) { p.miss_floor = -0.1; }},
      {"visible_fraction_50", [](DetectorProfile& p) { p.visible_fraction_50 = 1.5; }},
      {"visible_fraction_width", [](DetectorProfile& p) { p.visible_fraction_width = -1; }},
      {"height_50_px", [](DetectorProfile& p) { p.height_50_px = NAN; }},
      {"height_width_px", [](DetectorProfile& p) { p.height_width_px = -2; }},
      {"center_jitter", [](DetectorProfile& p) { p.center_jitter = -0.01; }},
      {"scale_sigma", [](DetectorProfile& p) { p.scale_sigma = 2; }},
      {"enlargement", [](DetectorProfile& p) { p.enlargement = 0; }},
      {"confidence_at_zero", [](DetectorProfile& p) { p.confidence_at_zero = 0; }},
      {"confidence_at_one", [](DetectorProfile& p) { p.confidence_at_one = 1.2; }},
      {"confidence_noise", [](DetectorProfile& p) { p.confidence_noise = -1; }},
      {"false_positive_rate", [](DetectorProfile& p) { p.false_positive_rate = -0.5; }},
      {"false_positive_rate", [](DetectorProfile& p) { p.false_positive_rate = 1000; }},
      {"false_positive_min_height_px", [](DetectorProfile& p) { p.false_positive_min_height_px = 0; }},
      {"false_positive_max_height", [](DetectorProfile& p) { p.false_positive_max_height = 1.5; }},
      {"false_positive_min_aspect", [](DetectorProfile& p) { p.false_positive_min_aspect = 0; }},
      {"false_positive_max_aspect", [](DetectorProfile& p) { p.false_positive_max_aspect = 0.1; }},
      {"false_positive_min_confidence", [](DetectorProfile& p) { p.false_positive_min_confidence = 0; }},
      {"false_positive_max_confidence", [](DetectorProfile& p) { p.false_positive_max_confidence = 0.1; }},
      {"confidence_threshold", [](DetectorProfile& p) { p.confidence_threshold = 1.01; }},
  };
  for (const Case& c : cases) {
    DetectorProfile p = DetectorProfile::FromName("yolo-tiny");
    c.change(p);
    try {
      p.Check();
      ADD_FAILURE() << "no InputError for " << c.field;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(c.field));
    }
    EXPECT_THROW(SimulatedDetector(p, 1, kImage), InputError) << c.field;
  }
}

TEST(SimulatedDetector, RejectsEmptyImage) {
  EXPECT_THROW(SimulatedDetector(DetectorProfile::FromName("perfect"), 1, cv::Size(0, 480)), InputError);
  EXPECT_THROW(SimulatedDetector(DetectorProfile::FromName("perfect"), 1, cv::Size(640, -1)), InputError);
}

TEST(DetectorProfile, ReportProbabilityHandValues) {
  DetectorProfile p;
  p.miss_floor = 0.1;
  p.visible_fraction_50 = 0.4;
  p.visible_fraction_width = 0.1;
  p.height_50_px = 40;
  p.height_width_px = 5;
  // No threshold: (1 - floor) * L(vf) * L(h).
  const double l_vf = 1 / (1 + std::exp(-(0.6 - 0.4) / 0.1));
  EXPECT_NEAR(p.ReportProbability(Person(1, 300, 200, 40, 0.6)), 0.9 * 0.5 * l_vf, 1e-12);
  EXPECT_NEAR(p.ReportProbability(Person(1, 300, 200, 45, 0.4)), 0.9 * 0.5 / (1 + std::exp(-1.0)), 1e-12);
  // A step threshold on the confidence (no noise): base = 1 for every quality here.
  p.confidence_threshold = 0.5;
  EXPECT_NEAR(p.ReportProbability(Person(1, 300, 200, 40, 0.6)), 0.9 * 0.5 * l_vf, 1e-12);
  p.confidence_at_zero = 0.1;  // base = 0.1 + 0.9 q with q = 0.5 * l_vf ~ 0.44: 0.496, below 0.5
  EXPECT_EQ(p.ReportProbability(Person(1, 300, 200, 40, 0.6)), 0.0);
  // Nothing visible, unknown class: never.
  EXPECT_EQ(p.ReportProbability(Person(1, 300, 200, 200, 0.0)), 0.0);
  EXPECT_EQ(p.ReportProbability(Person(1, 300, 200, 200, 1.0, "chair")), 0.0);
}

// ----------------------------------------------------------------------------------------------------
// Statistics against the configured profile

TEST(SimulatedDetector, MissRatePerBinMatchesConfiguredFunction) {
  const DetectorProfile p = NoFalsePositives(DetectorProfile::FromName("yolo-tiny"));
  SimulatedDetector detector(p, 11, kImage);
  const auto frames = RandomFrames(8000, 12, 400, 1);  // about 20,000 boxes
  const std::vector<double> h_edges = {0, 30, 50, 100, 1e9};
  const std::vector<double> vf_edges = {0, 0.3, 0.5, 0.8, 1.01};
  struct Bin {
    int n = 0, hits = 0;
    double expected = 0, variance = 0;
  };
  std::vector<Bin> bins(16);
  int total = 0;
  for (size_t k = 0; k < frames.size(); ++k) {
    const auto d = detector.DetectImage(static_cast<int>(k), frames[k]);
    for (const GroundTruthBox& t : frames[k]) {
      int hb = 0, vb = 0;
      while (t.full_box.height >= h_edges[hb + 1]) ++hb;
      while (t.visible_fraction >= vf_edges[vb + 1]) ++vb;
      Bin& b = bins[hb * 4 + vb];
      const double e = ExpectedReport(p, t.full_box.height, t.visible_fraction);
      ++b.n;
      ++total;
      b.hits += Find(d, t.instance_id) != nullptr;
      b.expected += e;
      b.variance += e * (1 - e);
    }
  }
  EXPECT_GT(total, 18000);
  for (int i = 0; i < 16; ++i) {
    const Bin& b = bins[i];
    ASSERT_GT(b.n, 200) << "bin " << i;
    const double recall = static_cast<double>(b.hits) / b.n;
    const double expected = b.expected / b.n;
    const double tolerance = 4 * std::sqrt(b.variance) / b.n + 0.005;
    EXPECT_NEAR(recall, expected, tolerance) << "height bin " << i / 4 << ", visibility bin " << i % 4;
    std::cout << "  height [" << h_edges[i / 4] << ", " << h_edges[i / 4 + 1] << ") visible ["
              << vf_edges[i % 4] << ", " << vf_edges[i % 4 + 1] << "): n " << b.n << " recall " << recall
              << " (configured " << expected << ")\n";
  }
  // The shape the profile promises: tall, well visible people are almost never missed; small or mostly
  // hidden ones often are.
  const auto recall = [&](int hb, int vb) {
    return static_cast<double>(bins[hb * 4 + vb].hits) / bins[hb * 4 + vb].n;
  };
  EXPECT_GT(recall(3, 3), 0.95);
  EXPECT_LT(recall(0, 3), 0.5);
  EXPECT_LT(recall(3, 0), 0.6);
}

TEST(SimulatedDetector, BoxErrorsMatchConfiguredJitterScaleAndEnlargement) {
  DetectorProfile p;
  p.center_jitter = 0.05;
  p.scale_sigma = 0.1;
  p.enlargement = 1.1;
  SimulatedDetector detector(p, 5, kImage);
  std::vector<double> dx, dy, lw, lh;
  for (int k = 0; k < 20000; ++k) {
    const double h = 50 + (k % 151);  // 50..200 px, centred: never clipped
    const GroundTruthBox t = Person(1, 320, 240, h, 1.0);
    const auto d = detector.DetectImage(k, {t});
    ASSERT_EQ(d.size(), 1u);
    const cv::Rect2d& b = d[0].box;
    const cv::Rect2d& g = t.full_box;
    dx.push_back((b.x + b.width / 2 - (g.x + g.width / 2)) / g.width);
    dy.push_back((b.y + b.height / 2 - (g.y + g.height / 2)) / g.height);
    lw.push_back(std::log(b.width / g.width));
    lh.push_back(std::log(b.height / g.height));
  }
  const auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  };
  const auto stddev = [&](const std::vector<double>& v) {
    const double m = mean(v);
    double s = 0;
    for (double x : v) s += (x - m) * (x - m);
    return std::sqrt(s / static_cast<double>(v.size()));
  };
  // Relative std error of a sample std at n = 20000: 1 / sqrt(2n) = 0.5 %.
  EXPECT_NEAR(stddev(dx), 0.05, 0.05 * 0.03);
  EXPECT_NEAR(stddev(dy), 0.05, 0.05 * 0.03);
  EXPECT_NEAR(mean(dx), 0, 0.002);
  EXPECT_NEAR(mean(dy), 0, 0.002);
  EXPECT_NEAR(stddev(lw), 0.1, 0.1 * 0.03);
  EXPECT_NEAR(stddev(lh), 0.1, 0.1 * 0.03);
  EXPECT_NEAR(std::exp(mean(lw)), 1.1, 0.004);
  EXPECT_NEAR(std::exp(mean(lh)), 1.1, 0.004);
}

TEST(SimulatedDetector, FalsePositivesArePoisson) {
  DetectorProfile p;
  p.false_positive_rate = 0.25;
  p.confidence_threshold = 0.1;
  SimulatedDetector detector(p, 3, kImage);
  const int frames = 20000;
  std::vector<int> counts;
  for (int k = 0; k < frames; ++k) {
    const auto d = detector.DetectImage(k, {});
    counts.push_back(static_cast<int>(d.size()));
    for (const Detection& x : d) {
      EXPECT_EQ(x.instance_id, -1);
      EXPECT_EQ(x.class_name, "person");
      EXPECT_GE(x.confidence, p.false_positive_min_confidence);
      EXPECT_LE(x.confidence, p.false_positive_max_confidence);
      EXPECT_GE(x.box.x, -0.5);
      EXPECT_GE(x.box.y, -0.5);
      EXPECT_LE(x.box.x + x.box.width, kImage.width - 0.5 + 1e-9);
      EXPECT_LE(x.box.y + x.box.height, kImage.height - 0.5 + 1e-9);
      EXPECT_GE(x.box.height, p.false_positive_min_height_px - 1e-9);
      EXPECT_LE(x.box.height, p.false_positive_max_height * kImage.height + 1e-9);
      const double aspect = x.box.width / x.box.height;
      EXPECT_GE(aspect, p.false_positive_min_aspect - 1e-9);
      EXPECT_LE(aspect, p.false_positive_max_aspect + 1e-9);
    }
  }
  double mean = 0, var = 0;
  for (int c : counts) mean += c;
  mean /= frames;
  for (int c : counts) var += (c - mean) * (c - mean);
  var /= frames;
  EXPECT_NEAR(mean, 0.25, 4 * std::sqrt(0.25 / frames));
  EXPECT_NEAR(var / mean, 1.0, 0.06);
  const double zero = static_cast<double>(std::count(counts.begin(), counts.end(), 0)) / frames;
  EXPECT_NEAR(zero, std::exp(-0.25), 0.012);

  // A threshold in the middle of the confidence range keeps half of them.
  p.confidence_threshold = 0.375;
  EXPECT_DOUBLE_EQ(p.ReportedFalsePositiveRate(), 0.125);
  SimulatedDetector thinned(p, 3, kImage);
  int kept = 0;
  for (int k = 0; k < frames; ++k) kept += static_cast<int>(thinned.DetectImage(k, {}).size());
  EXPECT_NEAR(static_cast<double>(kept) / frames, 0.125, 4 * std::sqrt(0.125 / frames));
}

TEST(SimulatedDetector, FalsePositiveCountsForLargerRatesAndSeveralClasses) {
  for (const double rate : {3.0, 20.0}) {
    DetectorProfile p;
    p.classes = {"person", "dog"};
    p.false_positive_rate = rate;
    SimulatedDetector detector(p, 17, kImage);
    const int frames = 5000;
    double mean = 0, square = 0;
    int dogs = 0, total = 0;
    for (int k = 0; k < frames; ++k) {
      const auto d = detector.DetectImage(k, {});
      mean += static_cast<double>(d.size());
      square += static_cast<double>(d.size() * d.size());
      for (const Detection& x : d) dogs += x.class_name == "dog";
      total += static_cast<int>(d.size());
    }
    mean /= frames;
    const double var = square / frames - mean * mean;
    EXPECT_NEAR(mean, rate, 4 * std::sqrt(rate / frames)) << rate;
    EXPECT_NEAR(var / mean, 1.0, 0.1) << rate;
    EXPECT_NEAR(static_cast<double>(dogs) / total, 0.5, 0.03) << rate;
  }
}

TEST(SimulatedDetector, YoloTinyMatchesItsTargets) {
  const DetectorProfile p = DetectorProfile::FromName("yolo-tiny");
  SimulatedDetector detector(p, 2024, kImage);
  const auto frames = RandomFrames(8000, 20, 450, 2);
  std::vector<double> ious, conf_large, conf_small;
  int tall_visible = 0, tall_visible_hits = 0, false_positives = 0;
  for (size_t k = 0; k < frames.size(); ++k) {
    const auto d = detector.DetectImage(static_cast<int>(k), frames[k]);
    for (const Detection& x : d) false_positives += x.instance_id == -1;
    for (const GroundTruthBox& t : frames[k]) {
      const Detection* x = Find(d, t.instance_id);
      const bool tall = t.full_box.height > 50 && t.visible_fraction >= 0.5;
      tall_visible += tall;
      if (!x) continue;
      tall_visible_hits += tall;
      ious.push_back(IntersectionOverUnion(x->box, t.full_box));
      if (t.full_box.height > 150 && t.visible_fraction > 0.8) conf_large.push_back(x->confidence);
      if (t.full_box.height < 40) conf_small.push_back(x->confidence);
    }
  }
  const double median_iou = Median(ious);
  const double recall = static_cast<double>(tall_visible_hits) / tall_visible;
  const double fp_rate = static_cast<double>(false_positives) / static_cast<double>(frames.size());
  std::cout << "  yolo-tiny: median IoU " << median_iou << ", recall (h > 50 px, visible >= 0.5) " << recall
            << " of " << tall_visible << ", false positives per frame " << fp_rate << ", median confidence "
            << Median(conf_large) << " (large) / " << Median(conf_small) << " (small)\n";
  EXPECT_GE(median_iou, 0.7);
  EXPECT_LE(median_iou, 0.8);
  EXPECT_NEAR(recall, 0.9, 0.04);
  EXPECT_GE(fp_rate, 0.1);
  EXPECT_LE(fp_rate, 0.3);
  EXPECT_GT(Median(conf_large), Median(conf_small) + 0.2);
  for (const double c : conf_small) EXPECT_GE(c, p.confidence_threshold);
}

TEST(SimulatedDetector, PerfectProfileIsExact) {
  SimulatedDetector detector(DetectorProfile::FromName("perfect"), 9, kImage);
  const auto frames = RandomFrames(500, 3, 470, 3);
  for (size_t k = 0; k < frames.size(); ++k) {
    std::vector<GroundTruthBox> truth = frames[k];
    truth.push_back(Person(10, 320, 240, 100, 0.0));  // nothing visible: never
    // Touching the image border: the clipped full box comes back unchanged.
    GroundTruthBox edge = Person(11, 0, 0, 60, 0.5);
    edge.full_box = cv::Rect2d(-0.5, -0.5, 17.25, 33.125);
    truth.push_back(edge);
    const auto d = detector.Detect(static_cast<int>(k), truth);
    ASSERT_EQ(d.size(), truth.size() - 1);
    for (const GroundTruthBox& t : truth) {
      if (t.instance_id == 10) continue;
      const Detection* x = Find(d, t.instance_id);
      ASSERT_NE(x, nullptr);
      EXPECT_EQ(x->box, t.full_box);
      EXPECT_EQ(x->confidence, 1.0);
      EXPECT_EQ(x->class_name, "person");
    }
    EXPECT_EQ(Find(d, 10), nullptr);
  }
}

TEST(SimulatedDetector, VisibleBoxSource) {
  DetectorProfile p;
  p.box_source = DetectorBoxSource::kVisible;
  SimulatedDetector detector(p, 1, kImage);
  const GroundTruthBox t = Person(4, 300, 200, 200, 0.5);
  const auto d = detector.DetectImage(0, {t});
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].box, t.visible_box);
}

TEST(SimulatedDetector, UnknownClassesAreNeverDetected) {
  DetectorProfile p = DetectorProfile::FromName("yolo-tiny");
  p.miss_floor = 0;
  SimulatedDetector detector(p, 4, kImage);
  for (int k = 0; k < 3000; ++k) {
    const auto d =
        detector.DetectImage(k, {Person(1, 320, 240, 300, 1.0, "chair"), Person(2, 200, 240, 300, 1.0, "box"),
                                 Person(3, 400, 240, 300, 1.0)});
    for (const Detection& x : d) {
      EXPECT_EQ(x.class_name, "person");
      EXPECT_TRUE(x.instance_id == 3 || x.instance_id == -1);
    }
  }
  // A profile that knows chairs detects them.
  p.classes = {"person", "chair"};
  SimulatedDetector chairs(p, 4, kImage);
  EXPECT_NE(Find(chairs.DetectImage(0, {Person(1, 320, 240, 300, 1.0, "chair")}), 1), nullptr);
}

// ----------------------------------------------------------------------------------------------------
// Latency and determinism

TEST(SimulatedDetector, LatencyReportsThePreviousFrame) {
  DetectorProfile p = DetectorProfile::FromName("yolo-tiny");
  SimulatedDetector now(p, 77, kImage);
  p.one_frame_latency = true;
  SimulatedDetector late(p, 77, kImage);
  const auto frames = RandomFrames(300, 30, 400, 4);
  int reported = 0;
  for (size_t k = 0; k < frames.size(); ++k) {
    const auto d = late.Detect(static_cast<int>(k), frames[k]);
    if (k == 0) {
      EXPECT_TRUE(d.empty());
      continue;
    }
    reported += static_cast<int>(d.size());
    EXPECT_TRUE(Same(d, now.Detect(static_cast<int>(k) - 1, frames[k - 1]))) << "frame " << k;
    EXPECT_TRUE(Same(d, late.DetectImage(static_cast<int>(k) - 1, frames[k - 1])));
  }
  EXPECT_GT(reported, 300);
}

TEST(SimulatedDetectorDeathTest, LatencyNeedsFramesInOrder) {
  DetectorProfile p = DetectorProfile::FromName("perfect");
  p.one_frame_latency = true;
  SimulatedDetector late(p, 1, kImage);
  late.Detect(0, {});
  EXPECT_DEATH(late.Detect(2, {}), "in order");
}

TEST(SimulatedDetector, DeterministicAndOrderIndependent) {
  const DetectorProfile p = DetectorProfile::FromName("yolo-tiny");
  const auto frames = RandomFrames(400, 20, 400, 5);
  SimulatedDetector a(p, 123, kImage), b(p, 123, kImage), other(p, 124, kImage);
  std::vector<std::vector<Detection>> forward, reverse(frames.size());
  for (size_t k = 0; k < frames.size(); ++k) forward.push_back(a.Detect(static_cast<int>(k), frames[k]));
  for (size_t k = frames.size(); k-- > 0;) reverse[k] = b.Detect(static_cast<int>(k), frames[k]);
  int differ = 0, nonempty = 0;
  for (size_t k = 0; k < frames.size(); ++k) {
    EXPECT_TRUE(Same(forward[k], reverse[k])) << "frame " << k;
    EXPECT_TRUE(Same(forward[k], a.DetectImage(static_cast<int>(k), frames[k]))) << "frame " << k;
    const auto o = other.DetectImage(static_cast<int>(k), frames[k]);
    differ += !Same(forward[k], o);
    nonempty += !forward[k].empty() || !o.empty();
  }
  // Continuous box errors: another seed changes every frame where anything is reported.
  EXPECT_GT(nonempty, 300);
  EXPECT_EQ(differ, nonempty);
  // Frames differ from each other for the same truth.
  const std::vector<GroundTruthBox> crowd = {Person(1, 100, 240, 300, 1.0), Person(2, 300, 240, 200, 0.9)};
  EXPECT_FALSE(Same(a.DetectImage(0, crowd), a.DetectImage(1, crowd)));
}

TEST(SimulatedDetector, OtherInstancesDoNotChangeAnInstance) {
  SimulatedDetector detector(NoFalsePositives(DetectorProfile::FromName("yolo-tiny")), 8, kImage);
  for (int k = 0; k < 500; ++k) {
    const GroundTruthBox t = Person(5, 320, 240, 60 + k % 200, 0.3 + 0.001 * k);
    const auto alone = detector.DetectImage(k, {t});
    const auto crowd =
        detector.DetectImage(k, {Person(1, 100, 240, 150, 1.0), t, Person(9, 500, 240, 90, 0.7)});
    const Detection* x = Find(crowd, 5);
    ASSERT_EQ(alone.empty(), x == nullptr);
    if (x) {
      EXPECT_TRUE(Same(alone, {*x}));
    }
  }
}

// ----------------------------------------------------------------------------------------------------
// JSON files

TEST(DetectorJson, RoundTripIsExact) {
  SimulatedDetector detector(DetectorProfile::FromName("yolo-tiny"), 31, kImage);
  const auto frames = RandomFrames(50, 20, 400, 6);
  nlohmann::json boxes = {{"frames", nlohmann::json::array()}};
  nlohmann::json detections = {{"frames", nlohmann::json::array()}};
  std::vector<std::string> stamps;
  std::vector<std::vector<Detection>> made;
  for (size_t k = 0; k < frames.size(); ++k) {
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "%.6f", 1.0 + static_cast<double>(k) / 30.0);
    stamps.push_back(stamp);
    made.push_back(detector.DetectImage(static_cast<int>(k), frames[k]));
    boxes["frames"].push_back(BoxesToJson(stamp, frames[k]));
    detections["frames"].push_back(DetectionsToJson(stamp, made.back()));
  }
  const TempFile boxes_file(boxes.dump(2)), detections_file(detections.dump());
  const BoxesByTimestamp read_boxes = ReadBoxesJson(boxes_file.path());
  const DetectionsByTimestamp read_detections = ReadDetectionsJson(detections_file.path());
  ASSERT_EQ(read_boxes.size(), frames.size());
  ASSERT_EQ(read_detections.size(), frames.size());
  for (size_t k = 0; k < frames.size(); ++k) {
    EXPECT_TRUE(Same(read_detections.at(stamps[k]), made[k]));
    const auto& b = read_boxes.at(stamps[k]);
    ASSERT_EQ(b.size(), frames[k].size());
    for (size_t i = 0; i < b.size(); ++i) {
      EXPECT_EQ(b[i].instance_id, frames[k][i].instance_id);
      EXPECT_EQ(b[i].class_name, frames[k][i].class_name);
      EXPECT_EQ(b[i].full_box, frames[k][i].full_box);
      EXPECT_EQ(b[i].visible_box, frames[k][i].visible_box);
      EXPECT_EQ(b[i].visible_pixels, frames[k][i].visible_pixels);
      EXPECT_EQ(b[i].visible_fraction, frames[k][i].visible_fraction);
    }
  }
  // The documented example, without "instance" (read as a false positive's -1).
  const TempFile example(R"({"frames": [{"timestamp": "1.033333", "detections":
      [{"class": "person", "box": [10, 20, 30, 40], "confidence": 0.83}]}]})");
  const auto e = ReadDetectionsJson(example.path());
  ASSERT_EQ(e.at("1.033333").size(), 1u);
  EXPECT_EQ(e.at("1.033333")[0].box, cv::Rect2d(10, 20, 30, 40));
  EXPECT_EQ(e.at("1.033333")[0].instance_id, -1);
}

void ExpectInputError(const std::string& content, bool boxes, const std::vector<std::string>& parts) {
  const TempFile f(content);
  try {
    if (boxes) {
      ReadBoxesJson(f.path());
    } else {
      ReadDetectionsJson(f.path());
    }
    ADD_FAILURE() << "no InputError for " << content;
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(f.path().string())) << content;
    for (const std::string& part : parts) EXPECT_THAT(e.what(), HasSubstr(part)) << content;
  }
}

TEST(DetectorJson, MalformedFilesGiveInputErrorsThatSayWhere) {
  const std::string ok_det = R"({"class": "person", "box": [1, 2, 3, 4], "confidence": 0.5, "instance": 2})";
  const auto det_file = [](const std::string& entry) {
    return R"({"frames": [{"timestamp": "0.0", "detections": []}, {"timestamp": "0.033", "detections": [)" +
           entry + "]}]}";
  };
  ExpectInputError("{\"frames\": [", false, {"not valid JSON"});
  ExpectInputError("1e3080", false, {"not valid JSON", "number overflow"});  // found by tests/fuzz
  ExpectInputError("[]", false, {"expected an object"});
  ExpectInputError("{}", false, {"missing 'frames'"});
  ExpectInputError(R"({"frames": {}})", false, {"'frames' must be an array"});
  ExpectInputError(R"({"frames": [], "extra": 1})", false, {"unknown key 'extra'"});
  ExpectInputError(R"({"frames": [{"timestamp": 1.0, "detections": []}]})", false,
                   {"frames[0]", "'timestamp' must be a non-empty string"});
  ExpectInputError(R"({"frames": [{"timestamp": "abc", "detections": []}]})", false, {"frames[0]", "abc"});
  ExpectInputError(R"({"frames": [{"timestamp": "1", "detections": []}, {"timestamp": "1", "detections": []})"
                   "]}",
                   false, {"frames[1] (timestamp 1)", "repeated timestamp"});
  ExpectInputError(R"({"frames": [{"timestamp": "1", "detections": 3}]})", false,
                   {"'detections' must be an array"});
  ExpectInputError(R"({"frames": [{"timestamp": "1", "boxes": []}]})", false, {"unknown key 'boxes'"});
  ExpectInputError(det_file(ok_det + ", 5"), false,
                   {"frames[1] (timestamp 0.033): detections[1]", "expected an object"});
  ExpectInputError(det_file(R"({"class": "person", "box": [1, 2, 3], "confidence": 0.5})"), false,
                   {"detections[0]", "'box' must be [x, y, w, h]"});
  ExpectInputError(det_file(R"({"class": "person", "box": [1, 2, -3, 4], "confidence": 0.5})"), false,
                   {"'box'"});
  ExpectInputError(det_file(R"({"class": "person", "box": [1, "2", 3, 4], "confidence": 0.5})"), false,
                   {"'box'"});
  ExpectInputError(det_file(R"({"class": "person", "box": [1, 2, 3, 4], "confidence": 0})"), false,
                   {"'confidence' must be a number in (0, 1]"});
  ExpectInputError(det_file(R"({"class": "person", "box": [1, 2, 3, 4], "confidence": "high"})"), false,
                   {"'confidence'"});
  ExpectInputError(det_file(R"({"class": 7, "box": [1, 2, 3, 4], "confidence": 0.5})"), false, {"'class'"});
  ExpectInputError(det_file(R"({"box": [1, 2, 3, 4], "confidence": 0.5})"), false, {"missing 'class'"});
  ExpectInputError(det_file(R"({"class": "person", "box": [1, 2, 3, 4], "confidence": 0.5, "instance": 0})"),
                   false, {"'instance'"});
  ExpectInputError(
      det_file(R"({"class": "person", "box": [1, 2, 3, 4], "confidence": 0.5, "instance": 1.5})"), false,
      {"'instance' must be an integer"});
  // 2^64 - 1 once came back as -1 (a false positive) through get<int64_t>.
  ExpectInputError(
      det_file(R"({"class": "person", "box": [1, 2, 3, 4], "confidence": 0.5, "instance": 18446744073709551615})"),
      false, {"'instance' must be an integer in [-1, 65535]"});
  ExpectInputError(det_file(R"({"class": "person", "box": [1, 2, 3, 4], "confidence": 0.5, "score": 1})"),
                   false, {"unknown key 'score'"});

  const auto box_file = [](const std::string& entry) {
    return R"({"frames": [{"timestamp": "2.5", "boxes": [)" + entry + "]}]}";
  };
  const std::string good_box =
      R"("class": "person", "full_box": [0, 0, 10, 20], "visible_box": [0, 0, 10, 10],
                                   "visible_pixels": 80)";
  EXPECT_NO_THROW(ReadBoxesJson(
      TempFile(box_file(R"({"instance": 1, "visible_fraction": 0.5, )" + good_box + "}")).path()));
  ExpectInputError(box_file(R"({"instance": 0, "visible_fraction": 0.5, )" + good_box + "}"), true,
                   {"frames[0] (timestamp 2.5): boxes[0]", "'instance' must be an integer in [1, 65535]"});
  ExpectInputError(box_file(R"({"instance": 1, "visible_fraction": 1.5, )" + good_box + "}"), true,
                   {"'visible_fraction' must be a number in [0, 1]"});
  ExpectInputError(box_file(R"({"instance": 1, )" + good_box + "}"), true, {"missing 'visible_fraction'"});
  ExpectInputError(
      box_file(R"({"instance": 1, "visible_fraction": 0.5, "visible_pixels": -1, "class": "person",
                                "full_box": [0, 0, 10, 20], "visible_box": [0, 0, 10, 10]})"),
      true, {"'visible_pixels'"});

  try {
    ReadDetectionsJson("/nonexistent/doe/detections.json");
    ADD_FAILURE() << "no InputError for a missing file";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/doe/detections.json"));
  }
}

TEST(IntersectionOverUnion, HandValues) {
  EXPECT_DOUBLE_EQ(IntersectionOverUnion({0, 0, 10, 10}, {0, 0, 10, 10}), 1.0);
  EXPECT_DOUBLE_EQ(IntersectionOverUnion({0, 0, 10, 10}, {5, 0, 10, 10}), 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(IntersectionOverUnion({0, 0, 10, 10}, {20, 0, 10, 10}), 0.0);
  EXPECT_DOUBLE_EQ(IntersectionOverUnion({}, {}), 0.0);
}

}  // namespace
}  // namespace doe::sim
