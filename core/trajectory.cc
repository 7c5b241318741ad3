#include "core/trajectory.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "core/error.h"
#include "core/text.h"

namespace doe {

TrajectoryFile ReadTumTrajectory(const std::filesystem::path& path) {
  return ParseTumTrajectory(ReadTextFile(path), path.string());
}

TrajectoryFile ParseTumTrajectory(std::string_view text, const std::string& name) {
  struct Row {
    double stamp;
    int line;
    Pose pose;
  };
  std::vector<Row, Eigen::aligned_allocator<Row>> rows;
  TrajectoryFile out;

  for (const TextLine& line : SplitDataLines(text)) {
    if (line.fields.size() != 8) {
      throw InputError(AtLine(name, line.number,
                              "expected 8 numbers, got " + std::to_string(line.fields.size()) +
                                  " (timestamp tx ty tz qx qy qz qw)"));
    }
    double v[8];
    bool has_nan = false;
    for (int i = 0; i < 8; ++i) {
      const auto value = ParseDouble(line.fields[i]);
      if (!value) {
        throw InputError(AtLine(name, line.number,
                                "field " + std::to_string(i + 1) + " '" + std::string(line.fields[i]) +
                                    "' is not a number"));
      }
      v[i] = *value;
      if (std::isnan(v[i])) has_nan = true;
      else if (!std::isfinite(v[i]))
        throw InputError(AtLine(name, line.number,
                                "field " + std::to_string(i + 1) + " is not finite"));
    }
    if (has_nan) {
      out.warnings.push_back(AtLine(name, line.number, "has NaNs, skipping line"));
      continue;
    }
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);  // Eigen's constructor takes w first
    // Scaled by the largest component before normalising: the squared norm of (1e200, 0, 0, 1)
    // overflows to infinity and Eigen's normalisation would silently give the identity.
    const double largest = q.coeffs().cwiseAbs().maxCoeff();
    if (largest > 0) q.coeffs() /= largest;
    if (q.squaredNorm() < 1e-20)
      throw InputError(AtLine(name, line.number, "zero quaternion (qx qy qz qw all 0)"));
    rows.push_back({v[0], line.number, PoseFromTranslationQuaternion({v[1], v[2], v[3]}, q)});
  }

  if (rows.empty()) throw InputError(name + ": no poses (empty trajectory)");

  // Stable sort keeps file order among equal stamps, so "the later line wins" below is well defined.
  std::vector<size_t> order(rows.size());
  std::iota(order.begin(), order.end(), size_t{0});
  const bool sorted = std::is_sorted(rows.begin(), rows.end(),
                                     [](const Row& a, const Row& b) { return a.stamp < b.stamp; });
  if (!sorted) {
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return rows[a].stamp < rows[b].stamp; });
    out.warnings.push_back(name + ": timestamps are not in increasing order; poses sorted by time");
  }
  for (size_t k = 0; k < order.size(); ++k) {
    const Row& row = rows[order[k]];
    if (k + 1 < order.size() && rows[order[k + 1]].stamp == row.stamp) {
      out.warnings.push_back(AtLine(name, row.line, "timestamp repeated on line " +
                                                        std::to_string(rows[order[k + 1]].line) +
                                                        "; the later line is used"));
      continue;
    }
    out.trajectory.Add(row.stamp, row.pose);
  }
  return out;
}

std::string FormatTumTrajectory(const Trajectory& trajectory, const std::string& header_comment) {
  std::string text;
  text.reserve(trajectory.size() * 96 + 128);
  if (!header_comment.empty()) text += "# " + header_comment + "\n";
  text += "# timestamp tx ty tz qx qy qz qw\n";
  // Room for the longest line: "%.6f"/"%.9f" of a finite double take at most 320 characters each (a
  // line of huge values, e.g. a stamp of 1e308, overran a 256-byte buffer; found by tests/fuzz).
  char buffer[8 * 330];
  for (size_t i = 0; i < trajectory.size(); ++i) {
    const Eigen::Vector3d t = trajectory.poses[i].translation();
    const Eigen::Quaterniond q = QuaternionOf(trajectory.poses[i]);
    const int n = std::snprintf(buffer, sizeof(buffer), "%.6f %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n",
                                trajectory.stamps[i], t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
    DOE_CHECK(n > 0 && static_cast<size_t>(n) < sizeof(buffer), "trajectory line longer than its buffer");
    text.append(buffer, static_cast<size_t>(n));
  }
  return text;
}

void WriteTumTrajectory(const std::filesystem::path& path, const Trajectory& trajectory,
                        const std::string& header_comment) {
  WriteTextFileAtomic(path, FormatTumTrajectory(trajectory, header_comment));
}

}  // namespace doe
