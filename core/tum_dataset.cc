#include "core/tum_dataset.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <system_error>

#include "core/error.h"
#include "core/text.h"

namespace doe {

std::string FormatStamp(double stamp) {
  // "%.6f" of a finite double is at most 317 characters (DBL_MAX has 309 digits); a stamp as big as
  // 1e308 is finite and must not be cut short (found by tests/fuzz, tum_list).
  char buffer[400];
  std::snprintf(buffer, sizeof(buffer), "%.6f", stamp);
  return buffer;
}

std::vector<TumListEntry> ReadTumList(const std::filesystem::path& path, std::vector<std::string>* warnings) {
  return ParseTumList(ReadTextFile(path), path.string(), warnings);
}

std::vector<TumListEntry> ParseTumList(std::string_view text, const std::string& name,
                                       std::vector<std::string>* warnings) {
  std::vector<TumListEntry> entries;
  int first_out_of_order = 0;  // line number, 0: none
  for (const TextLine& line : SplitDataLines(text)) {
    if (line.fields.size() != 2) {
      throw InputError(AtLine(name, line.number,
                              "expected 'timestamp filename', got " + std::to_string(line.fields.size()) +
                                  " fields"));
    }
    const auto stamp = ParseDouble(line.fields[0]);
    if (!stamp || !std::isfinite(*stamp)) {
      throw InputError(AtLine(name, line.number,
                              "timestamp '" + std::string(line.fields[0]) + "' is not a number"));
    }
    if (!first_out_of_order && !entries.empty() && *stamp < entries.back().stamp) first_out_of_order = line.number;
    entries.push_back({*stamp, std::string(line.fields[1])});
  }
  if (first_out_of_order && warnings)
    warnings->push_back(AtLine(name, first_out_of_order,
                               "timestamps are not in increasing order; the list is used sorted by time"));
  std::stable_sort(entries.begin(), entries.end(),
                   [](const TumListEntry& a, const TumListEntry& b) { return a.stamp < b.stamp; });
  for (size_t k = 1; k < entries.size(); ++k) {
    if (entries[k].stamp == entries[k - 1].stamp)
      throw InputError(name + ": timestamp " + FormatStamp(entries[k].stamp) + " is listed twice");
  }
  return entries;
}

std::string FormatTumList(const std::vector<TumListEntry>& entries, const std::string& header_comment) {
  std::string text = "# " + header_comment + "\n# timestamp filename\n";
  for (const TumListEntry& e : entries) text += FormatStamp(e.stamp) + " " + e.path + "\n";
  return text;
}

TumDataset TumDataset::Open(const std::filesystem::path& root) {
  std::error_code ec;
  if (!std::filesystem::is_directory(root, ec))
    throw InputError(root.string() + ": no such dataset folder");
  TumDataset d;
  d.root_ = root;
  d.rgb_ = ReadTumList(root / "rgb.txt", &d.warnings_);
  d.depth_ = ReadTumList(root / "depth.txt", &d.warnings_);
  if (d.rgb_.empty()) throw InputError((root / "rgb.txt").string() + ": lists no images");
  if (d.depth_.empty()) throw InputError((root / "depth.txt").string() + ": lists no images");

  std::vector<double> rgb_stamps, depth_stamps;
  for (const auto& e : d.rgb_) rgb_stamps.push_back(e.stamp);
  for (const auto& e : d.depth_) depth_stamps.push_back(e.stamp);
  d.frames_ = AssociateStamps(rgb_stamps, depth_stamps);
  if (d.frames_.empty())
    throw InputError(root.string() + ": no colour image has a depth image within 0.02 s");
  if (d.frames_.size() < d.rgb_.size()) {
    d.warnings_.push_back(root.string() + ": " + std::to_string(d.rgb_.size() - d.frames_.size()) +
                          " colour image(s) have no depth image within 0.02 s and are not used");
  }

  const std::filesystem::path gt = root / "groundtruth.txt";
  if (std::filesystem::exists(gt, ec)) {
    TrajectoryFile file = ReadTumTrajectory(gt);
    d.groundtruth_ = std::move(file.trajectory);
    d.warnings_.insert(d.warnings_.end(), file.warnings.begin(), file.warnings.end());
  }
  return d;
}

RgbdFrame TumDataset::LoadFrame(size_t frame, double depth_scale) const {
  DOE_CHECK(frame < frames_.size(), "frame index out of range");
  RgbdFrame out;
  out.timestamp = stamp(frame);
  out.color = ReadColorImage(root_ / rgb_[frames_[frame].first].path);
  const std::filesystem::path depth_path = root_ / depth_[frames_[frame].second].path;
  out.depth = ReadDepthImage(depth_path, depth_scale);
  if (out.depth.size() != out.color.size()) {
    throw InputError(depth_path.string() + ": depth is " + std::to_string(out.depth.cols) + "x" +
                     std::to_string(out.depth.rows) + " but its colour image is " +
                     std::to_string(out.color.cols) + "x" + std::to_string(out.color.rows));
  }
  return out;
}

TumDatasetWriter::TumDatasetWriter(std::filesystem::path root) : root_(std::move(root)) {
  std::error_code ec;
  if (std::filesystem::exists(root_, ec) && !std::filesystem::is_empty(root_, ec))
    throw InputError(root_.string() + ": exists and is not empty");
  for (const char* sub : {"rgb", "depth"}) {
    std::filesystem::create_directories(root_ / sub, ec);
    if (ec) throw InputError((root_ / sub).string() + ": cannot create folder: " + ec.message());
  }
}

void TumDatasetWriter::AddFrame(double stamp, const cv::Mat& color, const cv::Mat1f& depth,
                                double depth_scale, const std::vector<int>& png_params) {
  const std::string name = FileName(stamp);
  WriteImage(root_ / "rgb" / name, color, png_params);
  WriteDepthImage(root_ / "depth" / name, depth, depth_scale, png_params);
  ListFrame(stamp);
}

void TumDatasetWriter::ListFrame(double stamp) {
  DOE_CHECK(rgb_.empty() || stamp > rgb_.back().stamp, "frames must be added in time order");
  const std::string name = FileName(stamp);
  rgb_.push_back({stamp, "rgb/" + name});
  depth_.push_back({stamp, "depth/" + name});
}

void TumDatasetWriter::Finish(const std::optional<Trajectory>& groundtruth,
                              const std::string& header_comment) {
  if (groundtruth) WriteTumTrajectory(root_ / "groundtruth.txt", *groundtruth, header_comment);
  WriteTextFileAtomic(root_ / "depth.txt", FormatTumList(depth_, header_comment));
  // As TUM's associate.py writes it: no comment lines (ORB-SLAM3's rgbd_tum reads every line as a frame).
  std::string associations;
  for (size_t k = 0; k < rgb_.size(); ++k) {
    associations += FormatStamp(rgb_[k].stamp) + " " + rgb_[k].path + " " + FormatStamp(depth_[k].stamp) +
                    " " + depth_[k].path + "\n";
  }
  WriteTextFileAtomic(root_ / "associations.txt", associations);
  // rgb.txt last: its presence marks a finished dataset.
  WriteTextFileAtomic(root_ / "rgb.txt", FormatTumList(rgb_, header_comment));
}

}  // namespace doe
