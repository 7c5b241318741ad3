#include "filter/frame_inputs.h"

#include <algorithm>
#include <cmath>
#include <system_error>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/png_reader.h"
#include "core/text.h"

namespace doe::filter {

DetectionProvider::DetectionProvider(const TumDataset& dataset, DetectionSource source,
                                     const std::filesystem::path& file, const HogOptions& hog)
    : source_(source), hog_(hog) {
  std::filesystem::path table;
  std::error_code ec;
  if (source == DetectionSource::kDataset) {
    table = dataset.root() / "detections.json";
    if (!std::filesystem::exists(table, ec)) {
      description_ = "none (the dataset has no detections.json)";
      table.clear();
    }
  } else if (source == DetectionSource::kFile) {
    if (file.empty()) throw InputError("no detections file given");
    table = file;
  } else {
    description_ = source == DetectionSource::kHog ? "hog" : "none";
  }
  if (!table.empty()) {
    for (const auto& [stamp, detections] : ReadDetectionsJson(table)) rows_.push_back({std::stod(stamp), detections});
    std::sort(rows_.begin(), rows_.end(), [](const Row& a, const Row& b) { return a.stamp < b.stamp; });
    have_table_ = true;
    file_ = description_ = table.string();
  }
}

std::vector<Detection> DetectionProvider::At(double stamp, const cv::Mat& color) const {
  if (have_table_) {
    auto it = std::lower_bound(rows_.begin(), rows_.end(), stamp - 5e-4,
                               [](const Row& r, double t) { return r.stamp < t; });
    if (it == rows_.end() || std::abs(it->stamp - stamp) > 5e-4)
      throw InputError(file_ + ": no entry for the frame at timestamp " + FormatStamp(stamp) +
                       " (every frame needs one, with an empty list when nothing was detected)");
    return it->detections;
  }
  if (source_ == DetectionSource::kHog) return DetectPeopleHog(color, hog_);
  return {};
}

GroundTruthMasks::GroundTruthMasks(const TumDataset& dataset) : dataset_(&dataset) {
  std::error_code ec;
  const auto instances = dataset.root() / "instances.json";
  available_ = std::filesystem::is_directory(dataset.root() / "moving", ec) && std::filesystem::exists(instances, ec);
  if (!available_) return;
  dynamic_ids_ = ParseInstancesJson(ReadTextFile(instances), instances.string());
}

std::vector<bool> ParseInstancesJson(const std::string& text, const std::string& name) {
  std::vector<bool> dynamic_ids(65536, false);
  try {
    const auto j = nlohmann::json::parse(text);
    for (const auto& i : j.at("instances")) {
      // get<int>() of 1e300 is an undefined cast and of 2.5 a silent 2: the id must be an integer.
      const nlohmann::json& id = i.at("id");
      if (!id.is_number_integer() || (id.is_number_unsigned() && id.get<uint64_t>() > 65535) ||
          id.get<int64_t>() < 0 || id.get<int64_t>() > 65535)
        throw InputError(name + ": instance id must be an integer in [0, 65535], got " + id.dump());
      dynamic_ids[static_cast<size_t>(id.get<int64_t>())] = i.at("dynamic").get<bool>();
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(name + ": not a doe instances file: " + e.what());
  }
  return dynamic_ids;
}

void GroundTruthMasks::Load(size_t frame, cv::Size size, cv::Mat* moving, cv::Mat* instance) const {
  const std::string name =
      std::filesystem::path(dataset_->rgb()[dataset_->frames()[frame].first].path).filename().string();
  const auto moving_path = dataset_->root() / "moving" / name, instance_path = dataset_->root() / "mask" / name;
  *moving = ReadImageFile(moving_path, cv::IMREAD_UNCHANGED);
  if (moving->type() != CV_8UC1 || moving->size() != size)
    throw InputError(moving_path.string() + ": missing or not an 8-bit mask of the image size");
  if (instance) {
    *instance = ReadImageFile(instance_path, cv::IMREAD_UNCHANGED);
    if (!instance->empty() && (instance->type() != CV_16UC1 || instance->size() != size))
      throw InputError(instance_path.string() + ": not a 16-bit mask of the image size");
  }
}

}  // namespace doe::filter
