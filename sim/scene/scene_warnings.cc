// SceneWarnings (scene.h): what a scene allows but probably does not mean, from the description alone.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "sim/scene/scene.h"

namespace doe::sim {

std::vector<std::string> SceneWarnings(const SceneDescription& scene) {
  std::vector<std::string> warnings;
  if (!scene.office.enabled) return warnings;
  // A body is about 0.25 m wide: closer than that to a wall, it pokes into it.
  const double margin = 0.25;
  auto outside = [&](const Eigen::Vector2d& p) {
    return std::abs(p.x()) > scene.office.width / 2 - margin || std::abs(p.y()) > scene.office.depth / 2 - margin;
  };
  auto describe = [](const Eigen::Vector2d& p) {
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), "[%.2f, %.2f]", p.x(), p.y());
    return std::string(buffer);
  };
  for (const PersonDesc& p : scene.people) {
    const std::vector<Eigen::Vector2d> points = p.action == PersonAction::kWalk ? p.path.points : std::vector<Eigen::Vector2d>{p.position};
    for (const auto& point : points) {
      if (!outside(point)) continue;
      warnings.push_back(p.location.where + ": person '" + p.name + "' at " + describe(point) +
                         " is inside or beyond a wall of the office");
      break;
    }
  }
  for (const MoverDesc& m : scene.movers) {
    for (const auto& point : m.path.points) {
      if (!outside(point)) continue;
      warnings.push_back(m.object.location.where + ": mover '" + m.object.name + "' at " + describe(point) +
                         " is inside or beyond a wall of the office");
      break;
    }
  }
  return warnings;
}

}  // namespace doe::sim
