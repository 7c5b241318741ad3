// Trajectories: time-stamped poses, read from and written to TUM's trajectory format
// `timestamp tx ty tz qx qy qz qw` (one pose per line, world_from_camera, metres, seconds).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/pose.h"

namespace doe {

// Poses sorted by strictly increasing timestamp.
struct Trajectory {
  std::vector<double> stamps;                   // seconds
  std::vector<Pose, Eigen::aligned_allocator<Pose>> poses;  // world_from_camera at stamps[i]

  size_t size() const { return stamps.size(); }
  bool empty() const { return stamps.empty(); }
  void Add(double stamp, const Pose& pose) { stamps.push_back(stamp), poses.push_back(pose); }
};

// A trajectory file as read, with what the reader had to say about it.
struct TrajectoryFile {
  Trajectory trajectory;
  std::vector<std::string> warnings;  // "path:line: ..." for skipped or repaired lines
};

// Reads a TUM trajectory file (also a real groundtruth.txt as downloaded). Rules:
//  - comments ('#' first), blank lines, and space/tab/comma separators as in the TUM tools;
//  - every data line must hold exactly 8 numbers, else InputError "path:line: expected 8 numbers,
//    got N";
//  - a line with NaN is skipped with a warning (as TUM's evaluate_rpe.py does); infinity is an error;
//  - the quaternion is normalised; a zero quaternion is an error;
//  - lines need not be in time order (they are sorted); a repeated timestamp keeps the later line,
//    as the TUM tools' dictionaries do, with a warning;
//  - a file with no poses is an error.
TrajectoryFile ReadTumTrajectory(const std::filesystem::path& path);

// Parses the text of a trajectory file; `name` is used in messages in place of a path.
TrajectoryFile ParseTumTrajectory(std::string_view text, const std::string& name);

// Formats a trajectory in TUM's format: timestamp with 6 decimals, translation and quaternion with 9.
std::string FormatTumTrajectory(const Trajectory& trajectory, const std::string& header_comment = "");

// Writes FormatTumTrajectory atomically (temporary file and rename).
void WriteTumTrajectory(const std::filesystem::path& path, const Trajectory& trajectory,
                        const std::string& header_comment = "");

}  // namespace doe
