// Helpers shared by the core tests: random poses and trajectories, temporary folders.
#pragma once

#include <filesystem>
#include <random>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "core/pose.h"
#include "core/trajectory.h"

namespace doe::testing {

inline Pose RandomPose(std::mt19937& rng, double translation_range = 5.0) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(-translation_range, translation_range);
  Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  return PoseFromTranslationQuaternion({uniform(rng), uniform(rng), uniform(rng)}, q);
}

// A smooth trajectory of n poses at `rate` Hz starting at `start` seconds.
inline Trajectory SmoothTrajectory(size_t n, double rate = 30.0, double start = 1000.0) {
  Trajectory t;
  for (size_t i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) / rate;
    const Eigen::Vector3d p(std::sin(0.5 * s), 0.3 * std::cos(0.8 * s), 0.2 * s);
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.4 * std::sin(0.3 * s), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(0.2 * std::sin(0.7 * s), Eigen::Vector3d::UnitX()));
    t.Add(start + s, PoseFromTranslationQuaternion(p, q));
  }
  return t;
}

// A fresh, empty folder under the system temporary folder, removed at destruction.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    // The process id keeps concurrent runs of the suite (two checkouts, two users) apart.
    std::string name = std::string("doe_test_") + (info ? info->test_suite_name() : "x") + "_" +
                       (info ? info->name() : "y") + "_" + std::to_string(::getpid());
    for (char& c : name)
      if (c == '/') c = '_';
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace doe::testing
