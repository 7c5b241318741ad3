#include "sim/dataset/detector.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <sstream>
#include <utility>

#include "core/error.h"
#include "core/json_reader.h"
#include "core/random.h"
#include "core/text.h"
#include "sim/scene/scene.h"

namespace doe::sim {

namespace {

constexpr uint64_t kGamma = kSplitMix64Gamma;

uint64_t HashStream(uint64_t seed, uint64_t frame, uint64_t stream) {
  uint64_t h = Mix64(seed + kGamma);
  h = Mix64(h ^ (frame + 2 * kGamma));
  return Mix64(h ^ (stream + 3 * kGamma));
}

// The detector's draws (uniform, normal, Poisson) come from splitmix64 (core/random.h).
using Rng = SplitMix64;

double Logistic(double x, double centre, double width) {
  if (width <= 0) return x >= centre ? 1.0 : 0.0;
  return 1.0 / (1.0 + std::exp(-(x - centre) / width));
}

constexpr double kMinConfidence = 0.001;

// The part of a box inside the image [-0.5, W - 0.5) x [-0.5, H - 0.5); a box already inside is returned
// unchanged (bit for bit).
cv::Rect2d ClipToImage(const cv::Rect2d& b, cv::Size image) {
  const double x0 = -0.5, y0 = -0.5, x1 = image.width - 0.5, y1 = image.height - 0.5;
  if (b.x >= x0 && b.y >= y0 && b.x + b.width <= x1 && b.y + b.height <= y1) return b;
  const double left = std::max(b.x, x0), top = std::max(b.y, y0);
  const double right = std::min(b.x + b.width, x1), bottom = std::min(b.y + b.height, y1);
  if (right <= left || bottom <= top) return {};
  return {left, top, right - left, bottom - top};
}


void Require(bool ok, const std::string& field, double value, const std::string& rule) {
  if (!ok) throw InputError("detector profile: " + field + " = " + FormatNumber(value) + ": " + rule);
}

}  // namespace

void DetectorProfile::Check() const {
  if (classes.empty()) throw InputError("detector profile: classes: at least one class is needed");
  for (const std::string& c : classes) {
    if (c.empty()) throw InputError("detector profile: classes: a class name is empty");
  }
  Require(miss_floor >= 0 && miss_floor < 1, "miss_floor", miss_floor, "expected in [0, 1)");
  Require(visible_fraction_50 >= 0 && visible_fraction_50 <= 1, "visible_fraction_50", visible_fraction_50,
          "expected in [0, 1]");
  Require(visible_fraction_width >= 0 && std::isfinite(visible_fraction_width), "visible_fraction_width",
          visible_fraction_width, "expected >= 0");
  Require(height_50_px >= 0 && std::isfinite(height_50_px), "height_50_px", height_50_px, "expected >= 0");
  Require(height_width_px >= 0 && std::isfinite(height_width_px), "height_width_px", height_width_px,
          "expected >= 0");
  Require(center_jitter >= 0 && center_jitter <= 1, "center_jitter", center_jitter, "expected in [0, 1]");
  Require(scale_sigma >= 0 && scale_sigma <= 1, "scale_sigma", scale_sigma, "expected in [0, 1]");
  Require(enlargement > 0 && enlargement <= 10, "enlargement", enlargement, "expected in (0, 10]");
  Require(confidence_at_zero > 0 && confidence_at_zero <= 1, "confidence_at_zero", confidence_at_zero,
          "expected in (0, 1]");
  Require(confidence_at_one > 0 && confidence_at_one <= 1, "confidence_at_one", confidence_at_one,
          "expected in (0, 1]");
  Require(confidence_noise >= 0 && confidence_noise <= 1, "confidence_noise", confidence_noise,
          "expected in [0, 1]");
  Require(false_positive_rate >= 0 && false_positive_rate <= 100, "false_positive_rate", false_positive_rate,
          "expected in [0, 100]");
  Require(false_positive_min_height_px > 0 && std::isfinite(false_positive_min_height_px),
          "false_positive_min_height_px", false_positive_min_height_px, "expected > 0");
  Require(false_positive_max_height > 0 && false_positive_max_height <= 1, "false_positive_max_height",
          false_positive_max_height, "expected in (0, 1]");
  Require(false_positive_min_aspect > 0 && std::isfinite(false_positive_min_aspect),
          "false_positive_min_aspect", false_positive_min_aspect, "expected > 0");
  Require(false_positive_max_aspect >= false_positive_min_aspect && std::isfinite(false_positive_max_aspect),
          "false_positive_max_aspect", false_positive_max_aspect, "expected >= false_positive_min_aspect");
  Require(false_positive_min_confidence > 0 && false_positive_min_confidence <= 1,
          "false_positive_min_confidence", false_positive_min_confidence, "expected in (0, 1]");
  Require(
      false_positive_max_confidence >= false_positive_min_confidence && false_positive_max_confidence <= 1,
      "false_positive_max_confidence", false_positive_max_confidence,
      "expected in [false_positive_min_confidence, 1]");
  Require(confidence_threshold >= 0 && confidence_threshold <= 1, "confidence_threshold",
          confidence_threshold, "expected in [0, 1]");
}

bool DetectorProfile::Knows(const std::string& class_name) const {
  return std::find(classes.begin(), classes.end(), class_name) != classes.end();
}

namespace {

const cv::Rect2d& SourceBox(const DetectorProfile& p, const GroundTruthBox& t) {
  return p.box_source == DetectorBoxSource::kFull ? t.full_box : t.visible_box;
}

bool Detectable(const DetectorProfile& p, const GroundTruthBox& t) {
  const cv::Rect2d& b = SourceBox(p, t);
  return p.Knows(t.class_name) && t.visible_pixels > 0 && b.width > 0 && b.height > 0;
}

}  // namespace

double DetectorProfile::Quality(const GroundTruthBox& truth) const {
  return Logistic(truth.visible_fraction, visible_fraction_50, visible_fraction_width) *
         Logistic(SourceBox(*this, truth).height, height_50_px, height_width_px);
}

double DetectorProfile::ReportProbability(const GroundTruthBox& truth) const {
  if (!Detectable(*this, truth)) return 0.0;
  const double q = Quality(truth);
  const double base = confidence_at_zero + (confidence_at_one - confidence_at_zero) * q;
  double pass = 1.0;  // P(clamp(base + noise * n) >= threshold)
  if (confidence_threshold > kMinConfidence) {
    if (confidence_noise <= 0) {
      pass = base >= confidence_threshold ? 1.0 : 0.0;
    } else {
      pass = 0.5 * std::erfc((confidence_threshold - base) / (confidence_noise * std::numbers::sqrt2));
    }
  }
  return (1.0 - miss_floor) * q * pass;
}

double DetectorProfile::ReportedFalsePositiveRate() const {
  const double lo = false_positive_min_confidence, hi = false_positive_max_confidence;
  double pass;
  if (hi <= lo) {
    pass = lo >= confidence_threshold ? 1.0 : 0.0;
  } else {
    pass = std::clamp((hi - confidence_threshold) / (hi - lo), 0.0, 1.0);
  }
  return false_positive_rate * pass;
}

std::vector<std::string> DetectorProfile::KnownNames() { return kDetectorProfiles; }

DetectorProfile DetectorProfile::FromName(const std::string& name) {
  DetectorProfile p;
  p.name = name;
  if (name == "perfect") {
    p.false_positive_rate = 0;
    return p;
  }
  if (name == "yolo-tiny") {
    // Calibrated against the targets in the header (measured in tests/sim/detector_test.cc): recall
    // ~0.9 for people > 50 px tall and at least half visible, median IoU with the full box ~0.75.
    p.miss_floor = 0.04;
    p.visible_fraction_50 = 0.4;
    p.visible_fraction_width = 0.06;
    p.height_50_px = 45;
    p.height_width_px = 8;
    p.center_jitter = 0.06;
    p.scale_sigma = 0.1;
    p.enlargement = 1.10;
    p.confidence_at_zero = 0.3;
    p.confidence_at_one = 0.9;
    p.confidence_noise = 0.07;
    p.false_positive_rate = 0.2;
    p.confidence_threshold = 0.25;  // darknet's default detection threshold
    p.Check();
    return p;
  }
  std::string known;
  for (const std::string& n : KnownNames()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("unknown detector profile '" + name + "' (known: " + known + ")");
}

SimulatedDetector::SimulatedDetector(DetectorProfile profile, uint64_t seed, cv::Size image)
    : profile_(std::move(profile)), seed_(seed), image_(image) {
  profile_.Check();
  if (image_.width <= 0 || image_.height <= 0) {
    throw InputError("detector: image size " + std::to_string(image_.width) + "x" +
                     std::to_string(image_.height) + ": expected positive");
  }
}

std::vector<Detection> SimulatedDetector::Detect(int frame_index, const std::vector<GroundTruthBox>& truth) {
  DOE_CHECK(frame_index >= 0, "negative frame index " + std::to_string(frame_index));
  if (!profile_.one_frame_latency) return DetectImage(frame_index, truth);
  std::vector<Detection> out;
  if (frame_index > 0) {
    DOE_CHECK(previous_frame_ == frame_index - 1,
              "with latency, Detect must see the frames in order: frame " + std::to_string(frame_index) +
                  " after frame " + std::to_string(previous_frame_));
    out = DetectImage(frame_index - 1, previous_truth_);
  }
  previous_frame_ = frame_index;
  previous_truth_ = truth;
  return out;
}

std::vector<Detection> SimulatedDetector::DetectImage(int frame_index,
                                                      const std::vector<GroundTruthBox>& truth) const {
  DOE_CHECK(frame_index >= 0, "negative frame index " + std::to_string(frame_index));
  const DetectorProfile& p = profile_;
  const auto frame = static_cast<uint64_t>(frame_index);
  std::vector<Detection> out;
  std::set<int> seen;
  for (const GroundTruthBox& t : truth) {
    DOE_CHECK(t.instance_id >= 1, "ground-truth instance id 0");
    DOE_CHECK(seen.insert(t.instance_id).second, "repeated instance id " + std::to_string(t.instance_id));
    if (!Detectable(p, t)) continue;
    Rng rng(HashStream(seed_, frame, t.instance_id));
    // A fixed number of draws per instance, whatever the outcome.
    const double u_detect = rng.Uniform();
    const double n_confidence = rng.Normal();
    const double n_cx = rng.Normal(), n_cy = rng.Normal(), n_w = rng.Normal(), n_h = rng.Normal();

    const double q = p.Quality(t);
    if (u_detect >= (1.0 - p.miss_floor) * q) continue;
    double confidence = p.confidence_at_zero + (p.confidence_at_one - p.confidence_at_zero) * q +
                        p.confidence_noise * n_confidence;
    confidence = std::clamp(confidence, kMinConfidence, 1.0);
    if (confidence < p.confidence_threshold) continue;

    const cv::Rect2d& s = SourceBox(p, t);
    cv::Rect2d box = s;
    if (p.center_jitter > 0 || p.scale_sigma > 0 || p.enlargement != 1.0) {
      const double cx = s.x + 0.5 * s.width + p.center_jitter * s.width * n_cx;
      const double cy = s.y + 0.5 * s.height + p.center_jitter * s.height * n_cy;
      const double w = s.width * p.enlargement * std::exp(p.scale_sigma * n_w);
      const double h = s.height * p.enlargement * std::exp(p.scale_sigma * n_h);
      box = cv::Rect2d(cx - 0.5 * w, cy - 0.5 * h, w, h);
    }
    box = ClipToImage(box, image_);
    if (box.width <= 0 || box.height <= 0) continue;
    out.push_back({t.class_name, box, confidence, t.instance_id});
  }

  // Stream 0 is free: instance ids are >= 1.
  Rng rng(HashStream(seed_, frame, 0));
  const int count = rng.Poisson(p.false_positive_rate);
  const double min_h = p.false_positive_min_height_px;
  const double max_h = std::max(min_h, p.false_positive_max_height * image_.height);
  for (int i = 0; i < count; ++i) {
    const double h = std::exp(rng.Uniform(std::log(min_h), std::log(max_h)));
    const double w = h * rng.Uniform(p.false_positive_min_aspect, p.false_positive_max_aspect);
    const double x = w < image_.width ? rng.Uniform(-0.5, image_.width - 0.5 - w) : -0.5;
    const double y = h < image_.height ? rng.Uniform(-0.5, image_.height - 0.5 - h) : -0.5;
    const double confidence = rng.Uniform(p.false_positive_min_confidence, p.false_positive_max_confidence);
    const auto class_index = std::min(
        p.classes.size() - 1, static_cast<size_t>(rng.Uniform() * static_cast<double>(p.classes.size())));
    if (confidence < p.confidence_threshold) continue;
    const cv::Rect2d box = ClipToImage({x, y, w, h}, image_);
    if (box.width <= 0 || box.height <= 0) continue;
    out.push_back({p.classes[class_index], box, confidence, -1});
  }
  return out;
}

// ---------------------------------------------------------------------------------------------------------
// JSON

namespace {



}  // namespace

nlohmann::json BoxesToJson(const std::string& timestamp, const std::vector<GroundTruthBox>& boxes) {
  nlohmann::json list = nlohmann::json::array();
  for (const GroundTruthBox& b : boxes) {
    list.push_back({{"instance", b.instance_id},
                    {"class", b.class_name},
                    {"full_box", JsonBox(b.full_box)},
                    {"visible_box", JsonBox(b.visible_box)},
                    {"visible_pixels", b.visible_pixels},
                    {"visible_fraction", b.visible_fraction}});
  }
  return {{"timestamp", timestamp}, {"boxes", list}};
}

namespace {

BoxesByTimestamp ReadBoxes(const JsonFileReader& r) {
  return r.Frames<GroundTruthBox>("boxes", [&r](const nlohmann::json& e, const std::string& where) {
    r.OnlyKeys(e, {"instance", "class", "full_box", "visible_box", "visible_pixels", "visible_fraction"},
               where);
    GroundTruthBox b;
    b.instance_id = static_cast<uint16_t>(r.Integer(e, "instance", 1, 65535, where));
    b.class_name = r.String(e, "class", where);
    b.full_box = r.Box(e, "full_box", where);
    b.visible_box = r.Box(e, "visible_box", where);
    b.visible_pixels = static_cast<int>(r.Integer(e, "visible_pixels", 0, 1 << 30, where));
    b.visible_fraction = r.Number(e, "visible_fraction", 0, 1, false, where);
    return b;
  });
}

}  // namespace

BoxesByTimestamp ReadBoxesJson(const std::filesystem::path& path) { return ReadBoxes(JsonFileReader(path)); }

BoxesByTimestamp ParseBoxesJson(const std::string& text, const std::string& name) {
  return ReadBoxes(JsonFileReader(name, text));
}

}  // namespace doe::sim
