// The TUM RGB-D dataset layout (vision.in.tum.de/data/datasets/rgbd-dataset/file_formats):
//   rgb/<stamp>.png      8-bit colour         rgb.txt          "timestamp filename"
//   depth/<stamp>.png    16-bit, metres*5000  depth.txt        "timestamp filename"
//   groundtruth.txt      "timestamp tx ty tz qx qy qz qw" (world_from_camera)
// Colour and depth frames are paired with the benchmark's association rule (max 0.02 s).
// Reads real TUM downloads unchanged; writes the same layout plus associations.txt.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/association.h"
#include "core/camera.h"
#include "core/image.h"
#include "core/trajectory.h"

namespace doe {

// One line of rgb.txt or depth.txt.
struct TumListEntry {
  double stamp = 0.0;
  std::string path;  // relative to the dataset folder, e.g. "rgb/1305031102.175304.png"
};

// Reads rgb.txt / depth.txt: "timestamp filename" per line (comments and blank lines skipped).
// Throws InputError with path:line for a malformed line; entries come back sorted by time (a list
// out of order is sorted, with a warning naming the first line out of order added to `warnings`).
std::vector<TumListEntry> ReadTumList(const std::filesystem::path& path, std::vector<std::string>* warnings = nullptr);
// Parses the text of such a list; `name` is used in messages in place of a path.
std::vector<TumListEntry> ParseTumList(std::string_view text, const std::string& name,
                                       std::vector<std::string>* warnings = nullptr);
std::string FormatTumList(const std::vector<TumListEntry>& entries, const std::string& header_comment);

// "%.6f": the stamp as TUM writes it in file names and lists.
std::string FormatStamp(double stamp);

class TumDataset {
 public:
  // Opens a dataset folder: reads rgb.txt, depth.txt and (if present) groundtruth.txt, and pairs
  // colour with depth frames. Images are not read until LoadFrame. Throws InputError.
  static TumDataset Open(const std::filesystem::path& root);

  const std::filesystem::path& root() const { return root_; }
  const std::vector<TumListEntry>& rgb() const { return rgb_; }
  const std::vector<TumListEntry>& depth() const { return depth_; }
  // rgb-depth pairs: first indexes rgb(), second indexes depth(); sorted by colour stamp.
  const std::vector<Match>& frames() const { return frames_; }
  size_t size() const { return frames_.size(); }
  double stamp(size_t frame) const { return rgb_[frames_[frame].first].stamp; }
  const std::optional<Trajectory>& groundtruth() const { return groundtruth_; }
  const std::vector<std::string>& warnings() const { return warnings_; }

  // Loads colour and depth of frame i (index into frames()). Throws InputError for a missing or
  // corrupt image, or colour and depth of different sizes.
  RgbdFrame LoadFrame(size_t frame, double depth_scale = kTumDepthScale) const;

 private:
  std::filesystem::path root_;
  std::vector<TumListEntry> rgb_, depth_;
  std::vector<Match> frames_;
  std::optional<Trajectory> groundtruth_;
  std::vector<std::string> warnings_;
};

// Writes a dataset in the TUM layout into a folder that must not exist yet (or be empty).
// Add frames in time order, then Finish() to write the lists; until then the folder holds no
// rgb.txt, so it never looks like a complete dataset.
class TumDatasetWriter {
 public:
  explicit TumDatasetWriter(std::filesystem::path root);

  // Writes rgb/<stamp>.png and depth/<stamp>.png (`png_params` as for WriteImage) and lists them.
  void AddFrame(double stamp, const cv::Mat& color, const cv::Mat1f& depth,
                double depth_scale = kTumDepthScale, const std::vector<int>& png_params = {});
  // Lists a frame whose images the caller writes itself (e.g. on other threads) under
  // root()/rgb/FileName(stamp) and root()/depth/FileName(stamp). Call in time order.
  void ListFrame(double stamp);
  // "<stamp>.png" with the stamp as FormatStamp writes it.
  static std::string FileName(double stamp) { return FormatStamp(stamp) + ".png"; }
  // Writes rgb.txt, depth.txt, associations.txt and, if given, groundtruth.txt.
  void Finish(const std::optional<Trajectory>& groundtruth, const std::string& header_comment);

  const std::filesystem::path& root() const { return root_; }

 private:
  std::filesystem::path root_;
  std::vector<TumListEntry> rgb_, depth_;
};

}  // namespace doe
