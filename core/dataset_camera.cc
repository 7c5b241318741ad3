#include "core/dataset_camera.h"

#include <regex>
#include <system_error>

#include "core/camera_yaml.h"
#include "core/error.h"

namespace doe {

std::optional<DatasetCamera> FindDatasetCamera(const TumDataset& dataset) {
  std::error_code ec;
  const auto yaml = dataset.root() / "camera.yaml";
  if (std::filesystem::exists(yaml, ec)) {
    const CameraSettings settings = ReadCameraYaml(yaml);
    return DatasetCamera{settings.camera, yaml.string(), settings.depth_scale};
  }
  std::smatch m;
  const std::string name = std::filesystem::absolute(dataset.root()).lexically_normal().string();
  if (std::regex_search(name, m, std::regex("freiburg([123])")))
    return DatasetCamera{*PinholeCamera::Preset("fr" + m[1].str()),
                         "TUM fr" + m[1].str() + " preset (from the folder name)", kTumDepthScale};
  return std::nullopt;
}

DatasetCamera CameraForDataset(const TumDataset& dataset, const std::optional<PinholeCamera>& given) {
  if (given) return {*given, "given", kTumDepthScale};
  if (std::optional<DatasetCamera> found = FindDatasetCamera(dataset)) return *found;
  throw InputError(dataset.root().string() +
                   ": no camera.yaml and no freiburg1/2/3 in the folder name; give the camera with "
                   "--camera fr1|fr2|fr3|FILE.yaml");
}

}  // namespace doe
