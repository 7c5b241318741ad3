#include "filter/orb_extractor.h"

#include <algorithm>
#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "core/error.h"
#include "core/text.h"

namespace doe::filter {
namespace {

void Require(bool ok, const std::string& field, const std::string& value, const std::string& rule) {
  if (!ok) throw InputError("ORB option " + field + " = " + value + ": " + rule);
}

// A quadtree node: a half-open region and the indices of the keypoints inside it.
struct Node {
  float x0, y0, x1, y1;
  std::vector<int> points;
  bool Splittable() const { return points.size() > 1 && (x1 - x0 >= 1.0f || y1 - y0 >= 1.0f); }
};

void Split(const Node& node, const std::vector<cv::KeyPoint>& kps, std::vector<Node>& out) {
  const float mx = 0.5f * (node.x0 + node.x1), my = 0.5f * (node.y0 + node.y1);
  Node children[4] = {{node.x0, node.y0, mx, my, {}},
                      {mx, node.y0, node.x1, my, {}},
                      {node.x0, my, mx, node.y1, {}},
                      {mx, my, node.x1, node.y1, {}}};
  for (int i : node.points) {
    const cv::Point2f& p = kps[static_cast<size_t>(i)].pt;
    children[(p.x < mx ? 0 : 1) + (p.y < my ? 0 : 2)].points.push_back(i);
  }
  for (Node& c : children) {
    if (!c.points.empty()) out.push_back(std::move(c));
  }
}

// Spreads `kps` (one level, coordinates inside [x0, x1) x [y0, y1)) over the region: nodes are split
// into quadrants until there are `budget` of them (largest nodes first in the last round) or none can
// be split, then the strongest keypoint of each node is kept.
std::vector<cv::KeyPoint> DistributeQuadtree(const std::vector<cv::KeyPoint>& kps, float x0, float y0,
                                             float x1, float y1, int budget) {
  if (kps.empty() || budget <= 0) return {};
  const float w = x1 - x0, h = y1 - y0;
  const int roots_x = w >= h ? std::max(1, static_cast<int>(std::lround(w / h))) : 1;
  const int roots_y = h > w ? std::max(1, static_cast<int>(std::lround(h / w))) : 1;
  std::vector<Node> roots;
  for (int ry = 0; ry < roots_y; ++ry) {
    for (int rx = 0; rx < roots_x; ++rx) {
      roots.push_back({x0 + w * static_cast<float>(rx) / static_cast<float>(roots_x),
                       y0 + h * static_cast<float>(ry) / static_cast<float>(roots_y),
                       x0 + w * static_cast<float>(rx + 1) / static_cast<float>(roots_x),
                       y0 + h * static_cast<float>(ry + 1) / static_cast<float>(roots_y),
                       {}});
    }
  }
  for (size_t i = 0; i < kps.size(); ++i) {
    const cv::Point2f& p = kps[i].pt;
    const int rx = std::clamp(static_cast<int>((p.x - x0) / w * static_cast<float>(roots_x)), 0, roots_x - 1);
    const int ry = std::clamp(static_cast<int>((p.y - y0) / h * static_cast<float>(roots_y)), 0, roots_y - 1);
    roots[static_cast<size_t>(ry * roots_x + rx)].points.push_back(static_cast<int>(i));
  }
  std::vector<Node> nodes;
  for (Node& r : roots) {
    if (!r.points.empty()) nodes.push_back(std::move(r));
  }
  const size_t target = static_cast<size_t>(budget);
  while (nodes.size() < target) {
    const size_t splittable = static_cast<size_t>(
        std::count_if(nodes.begin(), nodes.end(), [](const Node& n) { return n.Splittable(); }));
    if (splittable == 0) break;
    if (nodes.size() + 3 * splittable < target) {
      std::vector<Node> next;
      for (const Node& n : nodes) {
        if (n.Splittable()) {
          Split(n, kps, next);
        } else {
          next.push_back(n);
        }
      }
      nodes = std::move(next);
      continue;
    }
    // Last round: split the most populated nodes one by one until the budget is reached.
    while (nodes.size() < target) {
      size_t best = nodes.size();
      for (size_t i = 0; i < nodes.size(); ++i) {
        if (nodes[i].Splittable() &&
            (best == nodes.size() || nodes[i].points.size() > nodes[best].points.size())) {
          best = i;
        }
      }
      if (best == nodes.size()) break;
      const Node parent = std::move(nodes[best]);
      nodes.erase(nodes.begin() + static_cast<std::ptrdiff_t>(best));
      Split(parent, kps, nodes);
    }
    break;
  }
  std::vector<cv::KeyPoint> kept;
  kept.reserve(nodes.size());
  for (const Node& n : nodes) {
    int best = n.points.front();
    for (int i : n.points) {
      if (kps[static_cast<size_t>(i)].response > kps[static_cast<size_t>(best)].response) best = i;
    }
    kept.push_back(kps[static_cast<size_t>(best)]);
  }
  if (kept.size() > target) {
    std::stable_sort(kept.begin(), kept.end(),
                     [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response > b.response; });
    kept.resize(target);
  }
  return kept;
}

// FAST with non-maximum suppression on the level's detection region [border, size - border) at
// threshold ini_fast, then again at min_fast in each cell of about `cell` pixels that found nothing
// (the cell plus FAST's 3-pixel ring, so the cells tile the region without overlap).
std::vector<cv::KeyPoint> DetectFastInCells(const cv::Mat& level, int border, const OrbOptions& o) {
  const int x0 = border - 3, y0 = border - 3;
  const int inner_w = level.cols - 2 * border, inner_h = level.rows - 2 * border;
  std::vector<cv::KeyPoint> corners;
  cv::FAST(level(cv::Rect(x0, y0, inner_w + 6, inner_h + 6)), corners, o.ini_fast, true);
  const int cols = std::max(1, inner_w / o.cell), rows = std::max(1, inner_h / o.cell);
  const int cell_w = (inner_w + cols - 1) / cols, cell_h = (inner_h + rows - 1) / rows;
  std::vector<int> found(static_cast<size_t>(cols * rows), 0);
  for (cv::KeyPoint& k : corners) {
    const int cx = std::min(cols - 1, (static_cast<int>(k.pt.x) - 3) / cell_w);
    const int cy = std::min(rows - 1, (static_cast<int>(k.pt.y) - 3) / cell_h);
    ++found[static_cast<size_t>(cy * cols + cx)];
    k.pt += cv::Point2f(static_cast<float>(x0), static_cast<float>(y0));
  }
  std::vector<cv::KeyPoint> weak;
  for (int cy = 0; cy < rows; ++cy) {
    for (int cx = 0; cx < cols; ++cx) {
      if (found[static_cast<size_t>(cy * cols + cx)] > 0) continue;
      const int cw = std::min(cell_w, inner_w - cx * cell_w), ch = std::min(cell_h, inner_h - cy * cell_h);
      if (cw <= 0 || ch <= 0) continue;
      const cv::Point origin(x0 + cx * cell_w, y0 + cy * cell_h);
      cv::FAST(level(cv::Rect(origin.x, origin.y, cw + 6, ch + 6)), weak, o.min_fast, true);
      for (cv::KeyPoint k : weak) {
        k.pt += cv::Point2f(static_cast<float>(origin.x), static_cast<float>(origin.y));
        corners.push_back(k);
      }
    }
  }
  return corners;
}

// Intensity centroid of the disc of radius `radius` around the keypoint; angle in degrees [0, 360).
float CentroidAngle(const cv::Mat& level, cv::Point pt, int radius) {
  long m01 = 0, m10 = 0;
  for (int dy = -radius; dy <= radius; ++dy) {
    const uchar* row = level.ptr<uchar>(pt.y + dy);
    const int half = static_cast<int>(std::sqrt(static_cast<double>(radius * radius - dy * dy)));
    long row_sum = 0;
    for (int dx = -half; dx <= half; ++dx) {
      const int v = row[pt.x + dx];
      m10 += dx * v;
      row_sum += v;
    }
    m01 += dy * row_sum;
  }
  float angle = cv::fastAtan2(static_cast<float>(m01), static_cast<float>(m10));
  if (angle >= 360.0f) angle -= 360.0f;
  return angle;
}

}  // namespace

void OrbOptions::Check() const {
  Require(features >= 1, "features", std::to_string(features), "must be >= 1");
  Require(levels >= 1 && levels <= 32, "levels", std::to_string(levels), "must be in 1..32");
  Require(std::isfinite(scale_factor) && scale_factor > 1.0 && scale_factor <= 4.0, "scale_factor",
          FormatNumber(scale_factor), "must be > 1 and <= 4");
  Require(ini_fast >= 1 && ini_fast <= 254, "ini_fast", std::to_string(ini_fast), "must be in 1..254");
  Require(min_fast >= 1 && min_fast <= ini_fast, "min_fast", std::to_string(min_fast),
          "must be in 1..ini_fast (" + std::to_string(ini_fast) + ")");
  Require(patch_size >= 7 && patch_size <= 63 && patch_size % 2 == 1, "patch_size",
          std::to_string(patch_size), "must be odd and in 7..63");
  Require(edge_threshold >= patch_size / 2 && edge_threshold <= 255, "edge_threshold",
          std::to_string(edge_threshold),
          "must be >= patch_size / 2 (" + std::to_string(patch_size / 2) + ") and <= 255");
  Require(cell >= 8 && cell <= 1000, "cell", std::to_string(cell), "must be in 8..1000");
}

OrbExtractor::OrbExtractor(const OrbOptions& options) : options_(options) {
  options_.Check();
  const double factor = 1.0 / options_.scale_factor;
  const double first = options_.features * (1.0 - factor) / (1.0 - std::pow(factor, options_.levels));
  int assigned = 0;
  for (int l = 0; l < options_.levels; ++l) {
    level_scales_.push_back(std::pow(options_.scale_factor, l));
    if (l + 1 < options_.levels) {
      level_budgets_.push_back(static_cast<int>(std::lround(first * std::pow(factor, l))));
      assigned += level_budgets_.back();
    } else {
      level_budgets_.push_back(std::max(options_.features - assigned, 0));
    }
  }
}

Features OrbExtractor::Extract(const cv::Mat& image) const {
  Features out;
  out.descriptors.create(0, 32, CV_8U);
  if (image.empty()) return out;
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    throw InputError("ORB extraction needs an 8-bit grey or BGR image, got type " +
                     cv::typeToString(image.type()));
  }
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = image;
  }
  const int border = options_.edge_threshold;
  const int radius = options_.patch_size / 2;
  cv::Mat level = grey;
  for (int l = 0; l < options_.levels; ++l) {
    if (l > 0) {
      // Sizes as OpenCV's ORB computes them, so that its pyramid (used for the descriptors) is ours.
      const float s = static_cast<float>(level_scales_[static_cast<size_t>(l)]);
      const cv::Size size(cvRound(static_cast<float>(grey.cols) / s),
                          cvRound(static_cast<float>(grey.rows) / s));
      if (size.width <= 2 * border || size.height <= 2 * border) break;
      cv::Mat next;
      cv::resize(level, next, size, 0, 0, cv::INTER_LINEAR_EXACT);
      level = next;
    }
    // A level too small for a patch and FAST's ring has no detection region.
    if (level.cols <= 2 * border || level.rows <= 2 * border) break;
    const std::vector<cv::KeyPoint> corners = DetectFastInCells(level, border, options_);
    const std::vector<cv::KeyPoint> kept =
        DistributeQuadtree(corners, static_cast<float>(border), static_cast<float>(border),
                           static_cast<float>(level.cols - border), static_cast<float>(level.rows - border),
                           level_budgets_[static_cast<size_t>(l)]);
    const float scale = static_cast<float>(level_scales_[static_cast<size_t>(l)]);
    for (cv::KeyPoint k : kept) {
      k.angle = CentroidAngle(level, cv::Point(cvRound(k.pt.x), cvRound(k.pt.y)), radius);
      k.octave = l;
      k.size = static_cast<float>(options_.patch_size) * scale;
      k.pt *= scale;
      out.keypoints.push_back(k);
    }
  }
  if (out.keypoints.empty()) return out;

  // Rotated BRIEF by OpenCV's ORB on the given keypoints: it builds the same pyramid, blurs each level
  // (Gaussian 7x7, sigma 2) and keeps the keypoints' angles and octaves. It drops keypoints closer than
  // edge_threshold to the level-0 border and regroups them by level; ours are grouped by level and far
  // enough from every border, so none may change: checked below.
  cv::Ptr<cv::ORB> orb = cv::ORB::create(options_.features, static_cast<float>(options_.scale_factor),
                                         options_.levels, options_.edge_threshold, 0, 2, cv::ORB::FAST_SCORE,
                                         options_.patch_size, options_.min_fast);
  std::vector<cv::KeyPoint> described = out.keypoints;
  orb->compute(grey, described, out.descriptors);
  DOE_CHECK(
      described.size() == out.keypoints.size() && out.descriptors.rows == static_cast<int>(described.size()),
      "OpenCV's ORB dropped keypoints");
  for (size_t i = 0; i < described.size(); ++i) {
    DOE_CHECK(described[i].pt == out.keypoints[i].pt && described[i].octave == out.keypoints[i].octave &&
                  described[i].angle == out.keypoints[i].angle,
              "OpenCV's ORB changed keypoint " + std::to_string(i));
  }
  DOE_CHECK(out.descriptors.type() == CV_8U && out.descriptors.cols == 32,
            "ORB descriptors are not 32 bytes");
  // ORB-SLAM (and OpenCV's descriptor code above) maps a level's pixel to level 0 by x * s, but with
  // the pixel-centre convention of the pyramid's resizing the point is at (x + 0.5) s - 0.5: coarse
  // keypoints would sit up to 0.5 (s - 1) px too far up and left (1.3 px at level 7). Harmless for
  // matching (descriptors are computed above on the level grid), but it biases the geometry when a
  // corner changes level as the camera approaches or recedes (measured: a 2 % scale error of the
  // trajectory at 320x240). Every user gets the corrected positions.
  for (cv::KeyPoint& k : out.keypoints) {
    const float shift = 0.5f * (static_cast<float>(level_scales_[static_cast<size_t>(k.octave)]) - 1.0f);
    k.pt += cv::Point2f(shift, shift);
  }
  return out;
}

}  // namespace doe::filter
