#include "sim/people/humanoid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <tuple>
#include <vector>

#include "core/error.h"
#include "sim/people/human_motion.h"
#include "sim/world/procedural_meshes.h"

namespace doe::sim {
namespace {

using V3 = Eigen::Vector3f;

const SkinnedMesh& Default() {
  static const SkinnedMesh mesh = MakeProceduralHumanoid({});
  return mesh;
}

TriangleMesh Posed(const SkinnedMesh& m, const Animation& a, double t) {
  AffineVector local;
  a.LocalPose(t, &local);
  TriangleMesh out;
  Skin(m, ForwardKinematics(m.skeleton, local), &out);
  return out;
}

// Total weight of vertex v on the given joints.
float WeightOn(const SkinnedMesh& m, size_t v, const std::set<int>& joints) {
  float w = 0;
  for (int k = 0; k < 4; ++k)
    if (m.weights[v][k] > 0 && joints.count(m.joints[v][k])) w += m.weights[v][k];
  return w;
}

std::set<int> Joints(const SkinnedMesh& m, std::initializer_list<const char*> names) {
  std::set<int> s;
  for (const char* n : names) {
    const int j = m.skeleton.Find(n);
    EXPECT_GE(j, 0) << n;
    s.insert(j);
  }
  return s;
}

void ExpectInputError(const std::function<void()>& f, const std::string& field, const std::string& value) {
  try {
    f();
    ADD_FAILURE() << "no InputError for " << field;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(field), std::string::npos) << msg;
    EXPECT_NE(msg.find(value), std::string::npos) << msg;
  }
}

TEST(Humanoid, TriangleCountSkinAndMeshAreWellFormed) {
  const SkinnedMesh& m = Default();
  ASSERT_NO_THROW(m.Check());
  EXPECT_EQ(MeshProblem(m.bind), "");
  EXPECT_GE(m.bind.triangle_count(), 15000u);
  EXPECT_LE(m.bind.triangle_count(), 25000u);
  EXPECT_EQ(m.skeleton.size(), 21u);
  for (const char* n :
       {"pelvis",    "spine",  "chest",      "neck",        "head",      "clavicle_l", "upper_arm_l",
        "forearm_l", "hand_l", "clavicle_r", "upper_arm_r", "forearm_r", "hand_r",     "thigh_l",
        "shin_l",    "foot_l", "toe_l",      "thigh_r",     "shin_r",    "foot_r",     "toe_r"})
    EXPECT_GE(m.skeleton.Find(n), 0) << n;
  for (const auto& uv : m.bind.uvs) {
    ASSERT_GE(uv.x(), 0.0f);
    ASSERT_LE(uv.x(), 1.0f);
    ASSERT_GE(uv.y(), 0.0f);
    ASSERT_LE(uv.y(), 1.0f);
  }
  RecordProperty("triangles", static_cast<int>(m.bind.triangle_count()));
  RecordProperty("vertices", static_cast<int>(m.bind.vertex_count()));
  std::printf("humanoid: %zu triangles, %zu vertices, atlas %dx%d\n", m.bind.triangle_count(),
              m.bind.vertex_count(), m.texture->width(), m.texture->height());
  // Detail levels scale the triangle count.
  HumanoidOptions coarse;
  coarse.detail = 1;
  EXPECT_LT(MakeProceduralHumanoid(coarse).bind.triangle_count(), m.bind.triangle_count() / 3);
}

TEST(Humanoid, RestPoseReproducesTheBindMesh) {
  const SkinnedMesh& m = Default();
  TriangleMesh out;
  Skin(m, ForwardKinematics(m.skeleton, m.skeleton.rest_local), &out);
  ASSERT_EQ(out.positions.size(), m.bind.positions.size());
  for (size_t v = 0; v < out.positions.size(); ++v) {
    ASSERT_LT((out.positions[v] - m.bind.positions[v]).norm(), 1e-5f) << v;
    ASSERT_LT((out.normals[v] - m.bind.normals[v]).norm(), 1e-4f) << v;
  }
}

TEST(Humanoid, HeightBuildAndFeetOnTheFloor) {
  for (const auto& [height, build] : {std::pair{1.75, 1.0}, {1.55, 0.7}, {1.95, 1.5}}) {
    HumanoidOptions o;
    o.height = height;
    o.build = build;
    const SkinnedMesh m = MakeProceduralHumanoid(o);
    ASSERT_NO_THROW(m.Check());
    float lo = 1e9f, hi = -1e9f, wide = 0;
    for (const V3& p : m.bind.positions) {
      lo = std::min(lo, p.z());
      hi = std::max(hi, p.z());
      if (p.z() > 1.2 * height / 1.75 && p.z() < 1.35 * height / 1.75) wide = std::max(wide, std::abs(p.x()));
    }
    EXPECT_NEAR(hi - lo, height, 0.02 * height) << height;
    EXPECT_NEAR(lo, 0.0f, 1e-4f) << height;
    // Girth follows the build: chest depth about 0.11 m x height/1.75 x build.
    EXPECT_NEAR(wide, 0.12 * height / 1.75 * build, 0.03 * height / 1.75 * build) << build;
  }
}

TEST(Humanoid, SurfaceIsClosedWhenWeldedByPosition) {
  const SkinnedMesh& m = Default();
  // uv seams duplicate vertices with identical positions: weld them, then every edge must be used by
  // exactly two triangles, once in each direction (closed and consistently oriented).
  std::map<std::tuple<float, float, float>, int> ids;
  std::vector<int> weld(m.bind.positions.size());
  for (size_t v = 0; v < weld.size(); ++v) {
    const V3& p = m.bind.positions[v];
    weld[v] = ids.emplace(std::tuple{p.x(), p.y(), p.z()}, static_cast<int>(ids.size())).first->second;
  }
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : m.bind.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = weld[static_cast<size_t>(t[k])], b = weld[static_cast<size_t>(t[(k + 1) % 3])];
      ASSERT_NE(a, b) << "degenerate triangle";
      ++directed[{a, b}];
    }
  int bad = 0;
  for (const auto& [e, n] : directed)
    if (n != 1 || directed.count({e.second, e.first}) == 0 || directed.at({e.second, e.first}) != 1) ++bad;
  EXPECT_EQ(bad, 0);
  // Outward normals: the shading normals point away from the body's vertical axis on the torso.
  int inward = 0;
  for (size_t v = 0; v < m.bind.positions.size(); ++v) {
    const V3& p = m.bind.positions[v];
    if (p.z() > 1.1f && p.z() < 1.3f && std::abs(p.y()) < 0.12f &&
        m.bind.normals[v].dot(V3(p.x(), p.y(), 0)) < 0)
      ++inward;
  }
  EXPECT_EQ(inward, 0);
}

TEST(Humanoid, RotatingTheLeftForearmMovesOnlyItsVertices) {
  const SkinnedMesh& m = Default();
  AffineVector local = m.skeleton.rest_local;
  const int fore = m.skeleton.Find("forearm_l");
  local[static_cast<size_t>(fore)].rotate(Eigen::AngleAxisf(1.2f, V3::UnitY()));
  TriangleMesh out;
  Skin(m, ForwardKinematics(m.skeleton, local), &out);
  const std::set<int> moving = Joints(m, {"forearm_l", "hand_l"});
  int moved = 0, wrong = 0;
  for (size_t v = 0; v < out.positions.size(); ++v) {
    const float d = (out.positions[v] - m.bind.positions[v]).norm();
    if (WeightOn(m, v, moving) == 0)
      wrong += d > 1e-6f;
    else
      moved += d > 1e-3f;
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(moved, 500);
  // The elbow blend keeps the surface connected: neighbouring vertices stay close.
  float longest = 0, longest_bind = 0;
  for (const auto& t : m.bind.triangles)
    for (int k = 0; k < 3; ++k) {
      const size_t a = static_cast<size_t>(t[k]), b = static_cast<size_t>(t[(k + 1) % 3]);
      longest = std::max(longest, (out.positions[a] - out.positions[b]).norm());
      longest_bind = std::max(longest_bind, (m.bind.positions[a] - m.bind.positions[b]).norm());
    }
  EXPECT_LT(longest, 1.5f * longest_bind);
}

// Orthographic front view (looking along -x) of a mesh textured from `texture`, `pixel` metres per pixel,
// with a simple Lambert term; also returns the silhouette.
cv::Mat Splat(const TriangleMesh& mesh, const Texture& texture, float pixel, cv::Mat* silhouette) {
  float y0 = 1e9f, y1 = -1e9f, z0 = 1e9f, z1 = -1e9f;
  for (const V3& p : mesh.positions) {
    y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y()), z0 = std::min(z0, p.z()), z1 = std::max(z1, p.z());
  }
  const int w = static_cast<int>((y1 - y0) / pixel) + 41, h = static_cast<int>((z1 - z0) / pixel) + 41;
  cv::Mat image(h, w, CV_8UC1, cv::Scalar(90)), depth(h, w, CV_32F, cv::Scalar(-1e9f));
  *silhouette = cv::Mat::zeros(h, w, CV_8UC1);
  auto px = [&](const V3& p) {
    return Eigen::Vector2f((p.y() - y0) / pixel + 20, (z1 - p.z()) / pixel + 20);
  };
  for (const auto& t : mesh.triangles) {
    const size_t i0 = static_cast<size_t>(t[0]), i1 = static_cast<size_t>(t[1]),
                 i2 = static_cast<size_t>(t[2]);
    const Eigen::Vector2f a = px(mesh.positions[i0]), b = px(mesh.positions[i1]), c = px(mesh.positions[i2]);
    const float area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    if (std::abs(area) < 1e-9f) continue;
    const int xa = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))));
    const int xb = std::min(w - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}))));
    const int ya = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}))));
    const int yb = std::min(h - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}))));
    for (int y = ya; y <= yb; ++y)
      for (int x = xa; x <= xb; ++x) {
        const Eigen::Vector2f q(static_cast<float>(x), static_cast<float>(y));
        const float l1 = ((c - b).x() * (q - b).y() - (c - b).y() * (q - b).x()) / area;
        const float l2 = ((a - c).x() * (q - c).y() - (a - c).y() * (q - c).x()) / area;
        const float l3 = 1 - l1 - l2;
        if (l1 < 0 || l2 < 0 || l3 < 0) continue;
        const float d =
            l1 * mesh.positions[i0].x() + l2 * mesh.positions[i1].x() + l3 * mesh.positions[i2].x();
        if (d <= depth.at<float>(y, x)) continue;
        depth.at<float>(y, x) = d;
        const Eigen::Vector2f uv = l1 * mesh.uvs[i0] + l2 * mesh.uvs[i1] + l3 * mesh.uvs[i2];
        const V3 n = (l1 * mesh.normals[i0] + l2 * mesh.normals[i1] + l3 * mesh.normals[i2]).normalized();
        const V3 rgb = texture.Sample(uv, pixel * 450.0f / static_cast<float>(texture.width()));
        const float shade = 0.45f + 0.55f * std::max(0.0f, n.x());
        image.at<uchar>(y, x) =
            cv::saturate_cast<uchar>(255 * shade * (0.3f * rgb.x() + 0.59f * rgb.y() + 0.11f * rgb.z()));
        silhouette->at<uchar>(y, x) = 255;
      }
  }
  return image;
}

int OrbInside(const cv::Mat& image, const cv::Mat& silhouette) {
  std::vector<cv::KeyPoint> keys;
  cv::ORB::create(1000)->detect(image, keys);
  cv::Mat inner;
  cv::erode(silhouette, inner, cv::Mat::ones(9, 9, CV_8U));
  int n = 0;
  for (const auto& k : keys) n += inner.at<uchar>(cv::Point(k.pt)) > 0;
  return n;
}

TEST(Humanoid, OrbFindsFeaturesOnThePerson) {
  // Person seen from the front at 1, 2 and 3 m by a 525 px focal length camera (as TUM's).
  for (uint64_t seed : {1u, 2u, 3u, 4u}) {
    HumanoidOptions o;
    o.seed = seed;
    const SkinnedMesh m = MakeProceduralHumanoid(o);
    for (float distance : {1.0f, 2.0f, 3.0f}) {
      cv::Mat silhouette;
      const cv::Mat image = Splat(m.bind, *m.texture, distance / 525.0f, &silhouette);
      const int n = OrbInside(image, silhouette);
      std::printf("seed %d at %.0f m: %d ORB features on the person (%dx%d px)\n", static_cast<int>(seed),
                  distance, n, image.cols, image.rows);
      EXPECT_GE(n, distance < 2.5f ? 40 : 20) << "seed " << seed << " at " << distance << " m";
    }
  }
}

TEST(Humanoid, DeterministicBySeed) {
  HumanoidOptions o;
  o.seed = 7;
  const SkinnedMesh a = MakeProceduralHumanoid(o), b = MakeProceduralHumanoid(o);
  ASSERT_EQ(a.bind.positions.size(), b.bind.positions.size());
  for (size_t v = 0; v < a.bind.positions.size(); ++v) ASSERT_EQ(a.bind.positions[v], b.bind.positions[v]);
  int differ = 0;
  o.seed = 8;
  const SkinnedMesh c = MakeProceduralHumanoid(o);
  for (float u = 0.05f; u < 1; u += 0.1f)
    for (float v = 0.05f; v < 1; v += 0.1f) {
      const Eigen::Vector2f uv(u, v);
      EXPECT_EQ(a.texture->Sample(uv, 0), b.texture->Sample(uv, 0));
      differ += (a.texture->Sample(uv, 0) - c.texture->Sample(uv, 0)).norm() > 0.05f;
    }
  EXPECT_GT(differ, 20);
}

TEST(Humanoid, BadOptionsAreInputErrors) {
  auto make = [](auto change) {
    return [change] {
      HumanoidOptions o;
      change(o);
      MakeProceduralHumanoid(o);
    };
  };
  ExpectInputError(make([](HumanoidOptions& o) { o.height = 0.5; }), "height", "height = 0.5:");
  ExpectInputError(make([](HumanoidOptions& o) { o.build = 2.0; }), "build", "build = 2:");
  ExpectInputError(make([](HumanoidOptions& o) { o.detail = 0; }), "detail", "0");
  const Skeleton& sk = Default().skeleton;
  ExpectInputError(
      [&] {
        WalkOptions w;
        w.speed = -1;
        MakeWalkAnimation(sk, w);
      },
      "speed", "-1");
  ExpectInputError(
      [&] {
        WalkOptions w;
        w.stride = 3;
        MakeWalkAnimation(sk, w);
      },
      "stride", "3");
  ExpectInputError(
      [&] {
        WalkOptions w;
        w.stride = 2.4;
        MakeWalkAnimation(sk, w);
      },
      "stride", "2.4");
  ExpectInputError(
      [&] {
        WalkOptions w;
        w.arm_swing_deg = 90;
        MakeWalkAnimation(sk, w);
      },
      "arm_swing_deg", "90");
  ExpectInputError(
      [&] {
        StandOptions s;
        s.turn_deg_per_s = 400;
        MakeStandAnimation(sk, s);
      },
      "turn_deg_per_s", "400");
  ExpectInputError(
      [&] {
        SitOptions s;
        s.seat_height = 0.1;
        MakeSitAnimation(sk, s);
      },
      "seat_height", "0.1");
  ExpectInputError(
      [&] {
        SitOptions s;
        s.gesture_amplitude = -1;
        MakeSitAnimation(sk, s);
      },
      "gesture_amplitude", "-1");
  ExpectInputError(
      [&] {
        SitOptions s;
        s.talk_rate_hz = 0;
        MakeSitAnimation(sk, s);
      },
      "talk_rate_hz", "0");
  Skeleton broken = sk;
  broken.names[static_cast<size_t>(broken.Find("shin_l"))] = "calf_l";
  ExpectInputError([&] { MakeWalkAnimation(broken, {}); }, "skeleton", "shin_l");
}

// ---- Motions ------------------------------------------------------------------------------------

// Vertices of the sole of a foot: weighted to the foot or toe and on z = 0 at rest.
std::vector<size_t> Sole(const SkinnedMesh& m, const char* foot, const char* toe) {
  const std::set<int> j = Joints(m, {foot, toe});
  std::vector<size_t> sole;
  for (size_t v = 0; v < m.bind.positions.size(); ++v)
    if (WeightOn(m, v, j) > 0.99f && m.bind.positions[v].z() < 0.003f) sole.push_back(v);
  return sole;
}

TEST(Walk, PeriodIsStrideOverSpeedAndTheMotionRepeats) {
  const SkinnedMesh& m = Default();
  WalkOptions o;
  o.speed = 1.3;
  o.stride = 1.3;
  auto walk = MakeWalkAnimation(m.skeleton, o);
  EXPECT_NEAR(walk->Duration(), 1.0, 1e-9);
  for (double t : {0.1, 0.45, 0.8}) {
    const TriangleMesh a = Posed(m, *walk, t), b = Posed(m, *walk, t + walk->Duration());
    const TriangleMesh c = Posed(m, *walk, t + 0.5 * walk->Duration());
    float diff = 0, half = 0;
    for (size_t v = 0; v < a.positions.size(); ++v) {
      diff = std::max(diff, (a.positions[v] - b.positions[v]).norm());
      half = std::max(half, (a.positions[v] - c.positions[v]).norm());
    }
    EXPECT_LT(diff, 2e-3f) << t;
    EXPECT_GT(half, 0.2f) << t;  // half a cycle later the other leg is in front
  }
}

TEST(Walk, StanceFootDoesNotSlideAndSwingFootLifts) {
  const SkinnedMesh& m = Default();
  for (const auto& [speed, stride] : {std::pair{1.2, 1.4}, {0.8, 1.0}, {1.6, 1.6}}) {
    WalkOptions o;
    o.speed = speed;
    o.stride = stride;
    auto walk = MakeWalkAnimation(m.skeleton, o);
    const double period = walk->Duration(), dt = period / 400;
    ASSERT_NEAR(period, stride / speed, 1e-9);
    for (int side = 0; side < 2; ++side) {
      const std::vector<size_t> sole = side == 0 ? Sole(m, "foot_l", "toe_l") : Sole(m, "foot_r", "toe_r");
      ASSERT_GT(sole.size(), 20u);
      const double offset = side == 0 ? 0.0 : 0.5;
      float worst = 0, lowest = 0, highest_contact = 0, swing_low = 1e9f;
      for (double phase = 0.0; phase < 1.0; phase += 0.01) {
        const double t = (phase + offset) * period + 3 * period;
        const TriangleMesh a = Posed(m, *walk, t), b = Posed(m, *walk, t + dt);
        float contact = 1e9f;
        for (size_t v : sole) {
          const V3 pa = a.positions[v] + V3(static_cast<float>(speed * t), 0, 0);
          const V3 pb = b.positions[v] + V3(static_cast<float>(speed * (t + dt)), 0, 0);
          contact = std::min(contact, pa.z());
          // Sliding is motion along the floor of a point touching it (the foot rolls heel to toe: points
          // just landing or lifting move vertically).
          if (phase < o.stance_fraction && pa.z() < 0.004f)
            worst = std::max(worst, static_cast<float>((pb - pa).head<2>().norm() / dt));
        }
        if (phase < o.stance_fraction) {
          highest_contact = std::max(highest_contact, contact);
          lowest = std::min(lowest, contact);
        } else if (phase > o.stance_fraction + 0.1 && phase < 0.9) {
          swing_low = std::min(swing_low, contact);
        }
      }
      std::printf(
          "walk %.1f m/s stride %.1f side %d: stance sole speed <= %.3f m/s, lowest %.4f m, swing "
          "clearance %.3f m\n",
          speed, stride, side, worst, lowest, swing_low);
      EXPECT_LT(worst, 0.1 * speed) << speed << " " << side;
      EXPECT_LT(highest_contact, 0.004f) << "stance foot off the ground";
      EXPECT_GT(lowest, -0.005f) << "foot below the floor";
      EXPECT_GT(swing_low, 0.01f) << "swing foot drags";
    }
  }
}

TEST(Walk, SmoothBetweenFrames) {
  const SkinnedMesh& m = Default();
  auto walk = MakeWalkAnimation(m.skeleton, {});
  const double dt = 1.0 / 30;
  TriangleMesh prev2 = Posed(m, *walk, 0), prev = Posed(m, *walk, dt);
  float step = 0, accel = 0;
  for (int i = 2; i < 90; ++i) {
    const TriangleMesh cur = Posed(m, *walk, i * dt);
    for (size_t v = 0; v < cur.positions.size(); v += 7) {
      step = std::max(step, (cur.positions[v] - prev.positions[v]).norm());
      accel = std::max(accel, (cur.positions[v] - 2 * prev.positions[v] + prev2.positions[v]).norm());
    }
    prev2 = std::move(prev);
    prev = cur;
  }
  std::printf("walk: largest vertex step %.3f m, second difference %.3f m per frame\n", step, accel);
  // A jump (a discontinuity) would show as a step far above the motion's speed; the swing leg's knee
  // peaks at about 40 m/s^2 (0.045 m per frame^2) just after toe-off.
  EXPECT_LT(step, 0.15f);
  EXPECT_LT(accel, 0.08f);
}

TEST(Stand, IdleIsSubtleFeetStayAndTurningTurns) {
  const SkinnedMesh& m = Default();
  auto stand = MakeStandAnimation(m.skeleton, {});
  EXPECT_EQ(stand->Duration(), 0);
  const std::vector<size_t> sole = Sole(m, "foot_l", "toe_l");
  const TriangleMesh first = Posed(m, *stand, 0);
  float body = 0, feet = 0;
  for (double t = 0; t < 10; t += 0.2) {
    const TriangleMesh cur = Posed(m, *stand, t);
    for (size_t v = 0; v < cur.positions.size(); ++v)
      body = std::max(body, (cur.positions[v] - first.positions[v]).norm());
    for (size_t v : sole) feet = std::max(feet, (cur.positions[v] - first.positions[v]).norm());
  }
  std::printf("stand: body moves up to %.3f m, soles %.4f m over 10 s\n", body, feet);
  EXPECT_GT(body, 0.01f);
  EXPECT_LT(body, 0.15f);
  EXPECT_LT(feet, 0.003f);
  StandOptions o;
  o.turn_deg_per_s = 45;
  auto turning = MakeStandAnimation(m.skeleton, o);
  AffineVector local;
  turning->LocalPose(2.0, &local);
  const V3 forward =
      ForwardKinematics(m.skeleton, local)[static_cast<size_t>(m.skeleton.Find("pelvis"))].linear().col(0);
  EXPECT_NEAR(std::atan2(forward.y(), forward.x()) * 180 / M_PI, 90.0, 4.0);
}

TEST(Sit, TorsoAlmostStillHandsGestureAndPlacement) {
  const SkinnedMesh& m = Default();
  const std::set<int> torso = Joints(m, {"pelvis", "spine", "chest"});
  const std::set<int> hands = Joints(m, {"hand_l", "hand_r"});
  SitOptions o;
  for (double amplitude : {1.0, 0.0}) {
    o.gesture_amplitude = o.head_amplitude = amplitude;
    auto sit = MakeSitAnimation(m.skeleton, o);
    const TriangleMesh first = Posed(m, *sit, 0);
    float torso_move = 0, hand_move = 0, all_move = 0;
    for (double t = 0; t <= 5.0; t += 1.0 / 30) {
      const TriangleMesh cur = Posed(m, *sit, t);
      for (size_t v = 0; v < cur.positions.size(); ++v) {
        const float d = (cur.positions[v] - first.positions[v]).norm();
        all_move = std::max(all_move, d);
        if (WeightOn(m, v, torso) > 0.999f) torso_move = std::max(torso_move, d);
        if (WeightOn(m, v, hands) > 0.999f) hand_move = std::max(hand_move, d);
      }
    }
    std::printf("sit amplitude %.0f: torso %.4f m, hands %.3f m, any vertex %.3f m over 5 s\n", amplitude,
                torso_move, hand_move, all_move);
    EXPECT_LT(torso_move, 0.015f);
    if (amplitude > 0)
      EXPECT_GT(hand_move, 0.05f);
    else
      EXPECT_LT(all_move, 0.01f);
  }
  // Placement: hip joints at seat height + clearance, thighs horizontal, feet on the floor.
  o.seat_height = 0.45;
  auto sit = MakeSitAnimation(m.skeleton, o);
  AffineVector local;
  sit->LocalPose(1.0, &local);
  const AffineVector g = ForwardKinematics(m.skeleton, local);
  auto at = [&](const char* n) -> V3 { return g[static_cast<size_t>(m.skeleton.Find(n))].translation(); };
  EXPECT_NEAR(0.5f * (at("thigh_l").z() + at("thigh_r").z()), 0.45f + 0.08f, 1e-4f);
  // Thighs horizontal, or sloping down a little when the lower legs are too short for the seat.
  EXPECT_NEAR(at("shin_l").z(), at("thigh_l").z(), 0.05f);
  EXPECT_GT(at("shin_l").x(), 0.35f);
  const TriangleMesh posed = Posed(m, *sit, 1.0);
  float floor = 1e9f;
  for (const V3& p : posed.positions) floor = std::min(floor, p.z());
  EXPECT_NEAR(floor, 0.0f, 0.005f);
}

TEST(Motions, DeterministicAndSeeded) {
  const SkinnedMesh& m = Default();
  SitOptions o;
  auto a = MakeSitAnimation(m.skeleton, o), b = MakeSitAnimation(m.skeleton, o);
  o.seed = 2;
  auto c = MakeSitAnimation(m.skeleton, o);
  AffineVector la, lb, lc;
  a->LocalPose(2.5, &la);
  b->LocalPose(2.5, &lb);
  c->LocalPose(2.5, &lc);
  float same = 0, differ = 0;
  for (size_t j = 0; j < la.size(); ++j) {
    same = std::max(same, (la[j].matrix() - lb[j].matrix()).norm());
    differ = std::max(differ, (la[j].matrix() - lc[j].matrix()).norm());
  }
  EXPECT_EQ(same, 0.0f);
  EXPECT_GT(differ, 0.01f);
  auto w1 = MakeWalkAnimation(m.skeleton, {}), w2 = MakeWalkAnimation(m.skeleton, {});
  w1->LocalPose(0.3, &la);
  w2->LocalPose(0.3, &lb);
  for (size_t j = 0; j < la.size(); ++j) EXPECT_EQ(la[j].matrix(), lb[j].matrix());
}

}  // namespace
}  // namespace doe::sim
