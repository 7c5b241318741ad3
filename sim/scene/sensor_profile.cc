// The sensor profiles a scene or `doe render --sensor` names (scene.h): each sets every field of a
// SensorDesc. Plain data only, so the scene parser can apply a profile without the sensor models.
#include <string>

#include "core/error.h"
#include "sim/scene/scene.h"

namespace doe::sim {

bool SensorDesc::IsClean() const {
  return depth_model == DepthModel::kNone && !dropouts && !color_noise && gain_drift == 0 && blur_samples <= 1 &&
         readout == 0 && !distortion;
}

SensorDesc SensorProfile(const std::string& name, uint64_t seed) {
  SensorDesc d;
  d.profile = name;
  d.seed = seed;
  auto kinect_depth = [&] { d.depth_model = DepthModel::kKinectV1; };
  auto blur = [&] {
    d.blur_samples = 5;
    d.exposure = 0.02;  // 20 ms: a dim indoor exposure at 30 Hz
  };
  auto rolling = [&] {
    d.readout = 0.03;  // about one frame period, as a Kinect v1 colour sensor
    d.band_rows = 16;
  };
  auto lens = [&] {
    d.distortion = true;
    d.coefficients = PinholeCamera::TumFr1().distortion;
  };
  if (name == "clean") {
  } else if (name == "kinect_v1") {
    kinect_depth();
    d.dropouts = true;
    d.color_noise = true;
  } else if (name == "nguyen") {
    d.depth_model = DepthModel::kNguyen;
    d.dropouts = true;
    d.color_noise = true;
  } else if (name == "depth_noise") {
    kinect_depth();
  } else if (name == "dropouts") {
    d.dropouts = true;
  } else if (name == "color_noise") {
    d.color_noise = true;
  } else if (name == "motion_blur") {
    blur();
  } else if (name == "rolling_shutter") {
    rolling();
  } else if (name == "distortion") {
    lens();
  } else if (name == "full") {
    kinect_depth();
    d.dropouts = true;
    d.color_noise = true;
    d.gain_drift = 0.05;
    blur();
    rolling();
    lens();
  } else {
    std::string list;
    for (const auto& p : kSensorProfiles) list += (list.empty() ? "" : ", ") + p;
    throw InputError("unknown sensor profile '" + name + "' (known: " + list + ")");
  }
  return d;
}

}  // namespace doe::sim
