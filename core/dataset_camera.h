// The camera of a dataset: given explicitly, else the dataset's camera.yaml, else the TUM preset named
// by a freiburg1/2/3 folder name (real TUM downloads: rgbd_dataset_freiburg1_xyz -> fr1).
#pragma once

#include <optional>
#include <string>

#include "core/camera.h"
#include "core/tum_dataset.h"

namespace doe {

struct DatasetCamera {
  PinholeCamera camera;
  std::string source;                   // "given", the camera.yaml path, or "TUM fr1 preset (...)"
  double depth_scale = kTumDepthScale;  // camera.yaml's RGBD.DepthMapFactor, else TUM's 5000
};

// InputError when none applies (the message says how to give one).
DatasetCamera CameraForDataset(const TumDataset& dataset, const std::optional<PinholeCamera>& given = {});

// As CameraForDataset, but nullopt instead of the error (filters that work in image coordinates
// without a camera).
std::optional<DatasetCamera> FindDatasetCamera(const TumDataset& dataset);

}  // namespace doe
