#include "filter/external_score.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/png_reader.h"
#include "core/image.h"
#include "core/text.h"
#include "filter/dynamic_filter.h"

namespace doe::filter {

namespace {

constexpr double kStampTolerance = 0.5e-3;  // seconds, as DetectionProvider matches boxes to frames

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// dynamic / static, 1 / 0, removed / kept.
std::optional<bool> ParseLabel(std::string_view field) {
  const std::string l = Lower(field);
  if (l == "dynamic" || l == "1" || l == "removed") return true;
  if (l == "static" || l == "0" || l == "kept") return false;
  return std::nullopt;
}

}  // namespace

long FrameAtStamp(const TumDataset& dataset, double stamp) {
  size_t lo = 0, hi = dataset.size();
  while (lo < hi) {  // the first frame with stamp >= `stamp` - tolerance
    const size_t mid = (lo + hi) / 2;
    if (dataset.stamp(mid) < stamp - kStampTolerance) lo = mid + 1;
    else hi = mid;
  }
  return lo < dataset.size() && std::abs(dataset.stamp(lo) - stamp) <= kStampTolerance ? static_cast<long>(lo) : -1;
}

JudgedKeypoints ReadJudgedKeypoints(const std::filesystem::path& file, const TumDataset& dataset, cv::Size image) {
  const std::string text = ReadTextFile(file);
  const std::vector<TextLine> lines = SplitDataLines(text);
  const std::string name = file.string();
  if (lines.empty()) throw InputError(name + ": no keypoint rows");
  // The columns: by name from a header line, else the first four.
  size_t c_stamp = 0, c_x = 1, c_y = 2, c_label = 3, first = 0;
  if (!ParseDouble(lines[0].fields[0])) {
    const TextLine& header = lines[0];
    auto column = [&](const char* wanted) {
      for (size_t k = 0; k < header.fields.size(); ++k)
        if (Lower(header.fields[k]) == wanted) return k;
      throw InputError(name + ":" + std::to_string(header.number) + ": the header has no '" + wanted +
                       "' column (expected timestamp, x, y, label)");
    };
    c_stamp = column("timestamp"), c_x = column("x"), c_y = column("y"), c_label = column("label");
    first = 1;
  }
  const size_t needed = std::max({c_stamp, c_x, c_y, c_label}) + 1;
  JudgedKeypoints out;
  out.frames.resize(dataset.size());
  long last_frame = -1;
  for (size_t k = first; k < lines.size(); ++k) {
    const TextLine& line = lines[k];
    const std::string where = name + ":" + std::to_string(line.number) + ": ";
    if (line.fields.size() < needed)
      throw InputError(where + "expected at least " + std::to_string(needed) + " fields, got " +
                       std::to_string(line.fields.size()));
    const std::optional<double> stamp = ParseDouble(line.fields[c_stamp]);
    if (!stamp || !std::isfinite(*stamp)) throw InputError(where + "'" + std::string(line.fields[c_stamp]) + "' is not a timestamp");
    // Rows of one frame usually follow each other: try the previous row's frame first.
    long frame = last_frame >= 0 && std::abs(dataset.stamp(static_cast<size_t>(last_frame)) - *stamp) <= kStampTolerance
                     ? last_frame
                     : FrameAtStamp(dataset, *stamp);
    if (frame < 0)
      throw InputError(where + "timestamp " + std::string(line.fields[c_stamp]) + " is not a frame of " +
                       dataset.root().string());
    last_frame = frame;
    JudgedKeypoint p;
    const std::optional<double> x = ParseDouble(line.fields[c_x]), y = ParseDouble(line.fields[c_y]);
    if (!x || !y || !(*x >= -0.5 && *x <= image.width - 0.5) || !(*y >= -0.5 && *y <= image.height - 0.5))
      throw InputError(where + "keypoint (" + std::string(line.fields[c_x]) + ", " + std::string(line.fields[c_y]) +
                       ") is outside the " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                       " image (x in [-0.5, " + FormatNumber(image.width - 0.5) + "], y in [-0.5, " +
                       FormatNumber(image.height - 0.5) + "])");
    p.x = static_cast<float>(*x), p.y = static_cast<float>(*y);
    const std::optional<bool> label = ParseLabel(line.fields[c_label]);
    if (!label)
      throw InputError(where + "label '" + std::string(line.fields[c_label]) +
                       "' is not dynamic or static (nor 1 / 0, removed / kept)");
    p.dynamic = *label;
    std::vector<JudgedKeypoint>& rows = out.frames[static_cast<size_t>(frame)];
    out.frames_listed += rows.empty();
    rows.push_back(p);
    ++out.rows;
  }
  if (out.rows == 0) throw InputError(name + ": no keypoint rows");
  return out;
}

Evaluation EvaluateJudged(const std::vector<JudgedKeypoint>& keypoints, const cv::Mat& moving, const cv::Mat& instance,
                          const std::vector<bool>& dynamic_ids, const std::vector<cv::Rect2d>& boxes) {
  std::vector<cv::KeyPoint> points(keypoints.size());
  FilterReport report;
  report.keypoints.resize(keypoints.size());
  for (size_t i = 0; i < keypoints.size(); ++i) {
    points[i].pt = cv::Point2f(keypoints[i].x, keypoints[i].y);
    report.keypoints[i].label = keypoints[i].dynamic ? Label::kDynamic : Label::kStatic;
    report.keypoints[i].in_box = InBox(points[i].pt, boxes);
  }
  return Evaluate(report, TruthAt(points, moving, instance, dynamic_ids));
}

void MaskScore::Add(const MaskScore& o) {
  moving.Add(o.moving), moving_tolerant.Add(o.moving_tolerant);
  instance.Add(o.instance), instance_tolerant.Add(o.instance_tolerant);
}

namespace {

// Strict and boundary-tolerant counts of `predicted` against `truth` (both 0 / non-zero CV_8UC1).
void Count(const cv::Mat& predicted, const cv::Mat& truth, int band, PixelConfusion* strict, PixelConfusion* tolerant) {
  cv::Mat band_mask;  // pixels whose neighbourhood holds both truth values
  if (band > 0) {
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * band + 1, 2 * band + 1));
    cv::Mat grown, shrunk;
    cv::dilate(truth, grown, kernel);  // borders: OpenCV's defaults leave the image edge no boundary
    cv::erode(truth, shrunk, kernel);
    band_mask = grown != shrunk;
  }
  for (int r = 0; r < truth.rows; ++r) {
    const uint8_t* p = predicted.ptr<uint8_t>(r);
    const uint8_t* t = truth.ptr<uint8_t>(r);
    const uint8_t* b = band > 0 ? band_mask.ptr<uint8_t>(r) : nullptr;
    for (int c = 0; c < truth.cols; ++c) {
      const bool positive = p[c] != 0, truly = t[c] != 0;
      long& s = positive ? (truly ? strict->tp : strict->fp) : (truly ? strict->fn : strict->tn);
      ++s;
      if (b && b[c]) continue;
      long& l = positive ? (truly ? tolerant->tp : tolerant->fp) : (truly ? tolerant->fn : tolerant->tn);
      ++l;
    }
  }
}

}  // namespace

MaskScore ScoreMask(const cv::Mat& predicted, const cv::Mat& moving, const cv::Mat& dynamic_instance, int band) {
  DOE_CHECK(predicted.type() == CV_8UC1 && moving.type() == CV_8UC1 && dynamic_instance.type() == CV_8UC1,
            "masks must be CV_8UC1");
  DOE_CHECK(predicted.size() == moving.size() && predicted.size() == dynamic_instance.size(), "masks of one size");
  DOE_CHECK(band >= 0, "band must be >= 0");
  MaskScore s;
  Count(predicted, moving, band, &s.moving, &s.moving_tolerant);
  Count(predicted, dynamic_instance, band, &s.instance, &s.instance_tolerant);
  return s;
}

std::vector<std::filesystem::path> ListFrameMasks(const std::filesystem::path& folder, const TumDataset& dataset) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) throw InputError(folder.string() + ": not a folder of masks");
  std::vector<std::filesystem::path> files(dataset.size());
  std::vector<std::filesystem::path> entries;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec))
    if (entry.is_regular_file() && Lower(entry.path().extension().string()) == ".png") entries.push_back(entry.path());
  if (ec) throw InputError(folder.string() + ": cannot list the folder: " + ec.message());
  std::sort(entries.begin(), entries.end());
  for (const auto& path : entries) {
    const std::optional<double> stamp = ParseDouble(path.stem().string());
    if (!stamp || !std::isfinite(*stamp))
      throw InputError(path.string() + ": not named by a timestamp (expected <timestamp>.png, as rgb/ names frames)");
    const long frame = FrameAtStamp(dataset, *stamp);
    if (frame < 0) throw InputError(path.string() + ": timestamp " + path.stem().string() + " is not a frame of " +
                                    dataset.root().string());
    std::filesystem::path& slot = files[static_cast<size_t>(frame)];
    if (!slot.empty()) throw InputError(path.string() + ": a second mask for the frame of " + slot.string());
    slot = path;
  }
  return files;
}

cv::Mat ReadPredictedMask(const std::filesystem::path& file, cv::Size size) {
  CheckImageFile(file);  // missing, too large (names the file)
  const cv::Mat raw = ReadImageFile(file, cv::IMREAD_UNCHANGED);
  if (raw.empty()) throw InputError(file.string() + ": not a readable PNG (corrupt or another format)");
  if (raw.depth() != CV_8U)
    throw InputError(file.string() + ": not an 8-bit mask (" + std::to_string(8 * raw.elemSize1()) + "-bit)");
  if (raw.size() != size)
    throw InputError(file.string() + ": " + std::to_string(raw.cols) + "x" + std::to_string(raw.rows) +
                     ", but the dataset's images are " + std::to_string(size.width) + "x" + std::to_string(size.height));
  cv::Mat grey;
  if (raw.channels() == 1) {
    grey = raw;
  } else {
    std::vector<cv::Mat> channels;
    cv::split(raw, channels);
    grey = channels[0].clone();
    // Colour (or palette, which OpenCV decodes to colour): any channel; an alpha channel is not a label.
    const size_t colours = channels.size() == 2 ? 1 : std::min<size_t>(channels.size(), 3);
    for (size_t c = 1; c < colours; ++c) cv::max(grey, channels[c], grey);
  }
  return grey != 0;
}

}  // namespace doe::filter
