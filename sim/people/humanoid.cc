#include "sim/people/humanoid.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/text.h"
#include "sim/world/procedural_textures.h"

namespace doe::sim {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kTexelsPerMetre = 450.0f;
constexpr int kAtlasWidth = 1024;
constexpr int kPad = 6;
constexpr int kTile = 256;
constexpr float kArmAngle = 40.0f * kPi / 180.0f;  // A-pose: arms out from vertical
using V3 = Eigen::Vector3f;

enum Material { kShirt, kTrousers, kSkin, kHair, kShoe, kSole, kSock, kBelt, kMaterials };

// A cross-section of a sweep at axial distance d: superellipse half-axes along e1 and e2 and an offset
// of its centre (model frame) from the axis point.
struct Key {
  float d, r1, r2;
  V3 off;
};

// A closed surface swept along a straight axis, with its joint chain and the material at each point.
struct Sweep {
  V3 origin, axis, e1;                // axis point at d = 0, unit axis, unit e1 (e2 = axis x e1)
  std::vector<Key> keys;              // increasing d, keys[0].d = 0
  float cap0 = 0, cap1 = 0;           // lengths of the rounded caps before d = 0 and after the last key
  float exponent = 2;                 // superellipse exponent (2 = ellipse, larger = boxier)
  int segments = 16, rings = 16;      // around the axis, and rings along the keyed body
  int cap_rings = 4;                  // rings on each cap (excluding the pole)
  std::vector<int> chain;             // joints along the axis
  std::vector<float> bounds, widths;  // weight boundaries between chain[k] and chain[k+1], half-widths
  std::function<Material(float d, float theta)> material;
};

struct Ring {
  float d;  // axial parameter (outside [0, length] on the caps)
  V3 centre;
  float r1, r2;   // half-axes (0 at a pole)
  float arc = 0;  // arc length along the profile from the start pole
};

float Smooth(float x) {
  const float t = std::clamp(x, 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

// Cubic Hermite through the keys with finite-difference tangents.
Key Interpolate(const std::vector<Key>& k, float d) {
  if (d <= k.front().d) return k.front();
  if (d >= k.back().d) return k.back();
  size_t i = 0;
  while (k[i + 1].d < d) ++i;
  auto tangent = [&](size_t j, auto get) -> decltype(get(k[0])) {
    const size_t a = j == 0 ? 0 : j - 1, b = std::min(j + 1, k.size() - 1);
    return (get(k[b]) - get(k[a])) / (k[b].d - k[a].d);
  };
  const float h = k[i + 1].d - k[i].d, t = (d - k[i].d) / h;
  const float h00 = 2 * t * t * t - 3 * t * t + 1, h10 = t * t * t - 2 * t * t + t;
  const float h01 = -2 * t * t * t + 3 * t * t, h11 = t * t * t - t * t;
  auto blend = [&](auto get) -> decltype(get(k[0])) {
    return h00 * get(k[i]) + h10 * h * tangent(i, get) + h01 * get(k[i + 1]) + h11 * h * tangent(i + 1, get);
  };
  Key out;
  out.d = d;
  out.r1 = blend([](const Key& q) { return q.r1; });
  out.r2 = blend([](const Key& q) { return q.r2; });
  out.off = blend([](const Key& q) -> V3 { return q.off; });
  return out;
}

std::vector<Ring> MakeRings(const Sweep& s) {
  std::vector<Ring> rings;
  const float length = s.keys.back().d;
  const Key first = s.keys.front(), last = s.keys.back();
  auto centre = [&](float d, const V3& off) -> V3 { return s.origin + d * s.axis + off; };
  rings.push_back({-s.cap0, centre(-s.cap0, first.off), 0, 0});
  for (int k = 1; k < s.cap_rings + 1; ++k) {
    const float phi = 0.5f * kPi * static_cast<float>(k) / static_cast<float>(s.cap_rings + 1);
    const float d = -s.cap0 * std::cos(phi);
    rings.push_back({d, centre(d, first.off), first.r1 * std::sin(phi), first.r2 * std::sin(phi)});
  }
  for (int k = 0; k <= s.rings; ++k) {
    const Key q = Interpolate(s.keys, length * static_cast<float>(k) / static_cast<float>(s.rings));
    rings.push_back({q.d, centre(q.d, q.off), q.r1, q.r2});
  }
  for (int k = s.cap_rings; k >= 1; --k) {
    const float phi = 0.5f * kPi * static_cast<float>(k) / static_cast<float>(s.cap_rings + 1);
    const float d = length + s.cap1 * std::cos(phi);
    rings.push_back({d, centre(d, last.off), last.r1 * std::sin(phi), last.r2 * std::sin(phi)});
  }
  rings.push_back({length + s.cap1, centre(length + s.cap1, last.off), 0, 0});
  for (size_t i = 1; i < rings.size(); ++i) {
    const float dr = 0.5f * (rings[i].r1 + rings[i].r2 - rings[i - 1].r1 - rings[i - 1].r2);
    rings[i].arc = rings[i - 1].arc + std::hypot((rings[i].centre - rings[i - 1].centre).norm(), dr);
  }
  return rings;
}

V3 RingPoint(const Sweep& s, const Ring& r, int j) {
  const float theta = 2.0f * kPi * static_cast<float>(j % s.segments) / static_cast<float>(s.segments);
  const float c = std::cos(theta), sn = std::sin(theta), e = 2.0f / s.exponent;
  const float a = std::copysign(std::pow(std::abs(c), e), c),
              b = std::copysign(std::pow(std::abs(sn), e), sn);
  const V3 e2 = s.axis.cross(s.e1);
  return r.centre + a * r.r1 * s.e1 + b * r.r2 * e2;
}

// Up to 4 joint weights along a chain at axial distance d.
void ChainWeights(const Sweep& s, float d, Eigen::Vector4i* joints, Eigen::Vector4f* weights) {
  std::vector<std::pair<float, int>> w;
  float reach = 1.0f;
  for (size_t k = 0; k < s.chain.size(); ++k) {
    const float t = k < s.bounds.size() ? Smooth((d - s.bounds[k] + s.widths[k]) / (2 * s.widths[k])) : 1.0f;
    const float here = reach * (k < s.bounds.size() ? 1.0f - t : 1.0f);
    if (here > 1e-4f) w.emplace_back(here, s.chain[k]);
    reach *= t;
  }
  std::sort(w.begin(), w.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  w.resize(std::min<size_t>(w.size(), 4));
  float sum = 0;
  for (const auto& p : w) sum += p.first;
  *joints = Eigen::Vector4i::Zero();
  *weights = Eigen::Vector4f::Zero();
  for (size_t k = 0; k < w.size(); ++k) {
    (*joints)[static_cast<int>(k)] = w[k].second;
    (*weights)[static_cast<int>(k)] = w[k].first / sum;
  }
}

// Where a sweep lies in the atlas (pixels, padding excluded).
struct Region {
  int x = 0, y = 0, w = 0, h = 0;
};

// Appends a sweep's vertices and triangles to the mesh, uvs into its atlas region.
void AppendSweep(const Sweep& s, const std::vector<Ring>& rings, const Region& reg, SkinnedMesh* m) {
  TriangleMesh& b = m->bind;
  const int base = static_cast<int>(b.positions.size());
  const float total = rings.back().arc;
  auto uv = [&](float u, float arc) {
    return Eigen::Vector2f((static_cast<float>(reg.x) + u * static_cast<float>(reg.w)) / kAtlasWidth,
                           static_cast<float>(reg.y) + arc / total * static_cast<float>(reg.h));
  };
  auto add = [&](const V3& p, const Eigen::Vector2f& t, float d) {
    b.positions.push_back(p);
    b.uvs.push_back(t);
    m->joints.emplace_back();
    m->weights.emplace_back();
    ChainWeights(s, d, &m->joints.back(), &m->weights.back());
  };
  const int n = static_cast<int>(rings.size()), S = s.segments;
  add(rings[0].centre, uv(0.5f, 0), rings[0].d);
  for (int i = 1; i < n - 1; ++i)
    for (int j = 0; j <= S; ++j)
      add(RingPoint(s, rings[static_cast<size_t>(i)], j),
          uv(static_cast<float>(j) / static_cast<float>(S), rings[static_cast<size_t>(i)].arc),
          rings[static_cast<size_t>(i)].d);
  add(rings.back().centre, uv(0.5f, total), rings.back().d);
  const int last = static_cast<int>(b.positions.size()) - 1;
  auto at = [&](int i, int j) { return base + 1 + (i - 1) * (S + 1) + j; };
  std::vector<Eigen::Vector3i> tris;
  for (int j = 0; j < S; ++j) tris.emplace_back(base, at(1, j + 1), at(1, j));
  for (int i = 1; i < n - 2; ++i)
    for (int j = 0; j < S; ++j) {
      tris.emplace_back(at(i, j), at(i, j + 1), at(i + 1, j + 1));
      tris.emplace_back(at(i, j), at(i + 1, j + 1), at(i + 1, j));
    }
  for (int j = 0; j < S; ++j) tris.emplace_back(last, at(n - 2, j), at(n - 2, j + 1));
  double volume = 0;
  for (const auto& t : tris)
    volume += b.positions[static_cast<size_t>(t[0])].dot(
        b.positions[static_cast<size_t>(t[1])].cross(b.positions[static_cast<size_t>(t[2])]));
  for (auto& t : tris) {
    if (volume < 0) std::swap(t[1], t[2]);
    b.triangles.push_back(t);
  }
}

// Smooth normals: face normals summed over vertices welded by position (uv seams share normals).
void ComputeNormals(TriangleMesh* mesh) {
  const size_t n = mesh->positions.size();
  std::vector<size_t> order(n), canon(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  auto less = [&](size_t a, size_t b) {
    const V3 &p = mesh->positions[a], &q = mesh->positions[b];
    return std::tie(p.x(), p.y(), p.z()) < std::tie(q.x(), q.y(), q.z());
  };
  std::sort(order.begin(), order.end(), less);
  for (size_t i = 0; i < n; ++i)
    canon[order[i]] =
        i > 0 && mesh->positions[order[i]] == mesh->positions[order[i - 1]] ? canon[order[i - 1]] : order[i];
  std::vector<V3> sum(n, V3::Zero());
  for (const auto& t : mesh->triangles) {
    const V3& a = mesh->positions[static_cast<size_t>(t[0])];
    const V3 f = (mesh->positions[static_cast<size_t>(t[1])] - a)
                     .cross(mesh->positions[static_cast<size_t>(t[2])] - a);
    for (int k = 0; k < 3; ++k) sum[canon[static_cast<size_t>(t[k])]] += f;
  }
  mesh->normals.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const V3 s = sum[canon[i]];
    mesh->normals[i] = s.norm() > 0 ? V3(s.normalized()) : V3(0, 0, 1);
  }
}

// ---- Clothing ----------------------------------------------------------------------------------

struct Outfit {
  std::array<cv::Mat, kMaterials> tiles;  // kTile x kTile BGR images per material
  int shirt_style = 0;                    // 0 plain, 1 check, 2 stripes, 3 plain with a chest print
  Eigen::Vector3f stripe_rgb;             // second colour of the stripes
  float stripe_period = 0.04f;            // m
  float sleeve = 0.2f;                    // sleeve length along the arm (m)
};

Eigen::Vector3f Pick(Rng& rng, std::initializer_list<Eigen::Vector3f> palette) {
  const int i = rng.Int(0, static_cast<int>(palette.size()) - 1);
  return *(palette.begin() + i);
}

Outfit MakeOutfit(uint64_t seed, float scale) {
  Rng rng(Hash64(seed ^ 0x68756d616eull));
  Outfit o;
  const cv::Size size(kTile, kTile);
  o.shirt_style = rng.Int(0, 3);
  FabricOptions shirt;
  shirt.rgb = Pick(rng, {{0.75f, 0.15f, 0.15f},
                         {0.2f, 0.35f, 0.65f},
                         {0.85f, 0.85f, 0.8f},
                         {0.25f, 0.5f, 0.3f},
                         {0.9f, 0.7f, 0.2f},
                         {0.45f, 0.25f, 0.55f},
                         {0.15f, 0.15f, 0.18f}});
  shirt.rgb2 = (shirt.rgb * 0.75f).cwiseMin(1.0f);
  shirt.thread_px = 2;
  if (o.shirt_style == 1) {
    shirt.rgb2 = Pick(rng, {{0.95f, 0.95f, 0.9f}, {0.1f, 0.1f, 0.12f}, {0.2f, 0.3f, 0.6f}});
    shirt.check_threads = 8;
  }
  o.stripe_rgb = Pick(rng, {{0.95f, 0.95f, 0.92f}, {0.08f, 0.08f, 0.1f}, {0.1f, 0.25f, 0.55f}});
  o.stripe_period = static_cast<float>(rng.Uniform(0.03, 0.06)) * scale;
  o.sleeve = (rng.Chance(0.5) ? 0.2f : 0.53f) * scale;
  o.tiles[kShirt] = FabricTexture(size, rng.Next(), shirt);
  FabricOptions trousers;
  trousers.rgb =
      Pick(rng, {{0.16f, 0.24f, 0.42f}, {0.62f, 0.55f, 0.4f}, {0.12f, 0.12f, 0.13f}, {0.35f, 0.36f, 0.38f}});
  trousers.rgb2 = (trousers.rgb * 1.35f).cwiseMin(1.0f);
  trousers.thread_px = 2;
  trousers.twill = true;
  o.tiles[kTrousers] = FabricTexture(size, rng.Next(), trousers);
  const Eigen::Vector3f skin =
      Pick(rng, {{0.92f, 0.76f, 0.65f}, {0.8f, 0.6f, 0.46f}, {0.6f, 0.42f, 0.3f}, {0.4f, 0.27f, 0.19f}});
  NoiseOptions n;
  n.rgb_a = skin * 0.9f;
  n.rgb_b = (skin * 1.04f).cwiseMin(1.0f);
  n.cells = 16;
  o.tiles[kSkin] = NoiseTexture(size, rng.Next(), n);
  const Eigen::Vector3f hair =
      Pick(rng, {{0.08f, 0.06f, 0.05f}, {0.3f, 0.2f, 0.1f}, {0.6f, 0.45f, 0.25f}, {0.5f, 0.5f, 0.5f}});
  n.rgb_a = hair * 0.5f;
  n.rgb_b = (hair * 1.5f + Eigen::Vector3f::Constant(0.05f)).cwiseMin(1.0f);
  n.cells = 32;
  n.octaves = 6;
  o.tiles[kHair] = NoiseTexture(size, rng.Next(), n);
  MetalOptions shoe;
  shoe.rgb = Pick(rng, {{0.1f, 0.1f, 0.1f}, {0.35f, 0.2f, 0.1f}, {0.85f, 0.85f, 0.85f}, {0.2f, 0.25f, 0.5f}});
  shoe.brushed = 0.0f;
  o.tiles[kShoe] = MetalTexture(size, rng.Next(), shoe);
  n.rgb_a = Eigen::Vector3f(0.75f, 0.73f, 0.7f);
  n.rgb_b = Eigen::Vector3f(0.95f, 0.95f, 0.93f);
  n.cells = 8;
  n.octaves = 4;
  o.tiles[kSole] = NoiseTexture(size, rng.Next(), n);
  FabricOptions sock;
  sock.rgb = Pick(rng, {{0.1f, 0.1f, 0.1f}, {0.9f, 0.9f, 0.9f}, {0.5f, 0.1f, 0.1f}});
  sock.rgb2 = sock.rgb * 0.8f;
  sock.thread_px = 2;
  o.tiles[kSock] = FabricTexture(size, rng.Next(), sock);
  n.rgb_a = Eigen::Vector3f(0.12f, 0.07f, 0.04f);
  n.rgb_b = Eigen::Vector3f(0.3f, 0.18f, 0.1f);
  o.tiles[kBelt] = NoiseTexture(size, rng.Next(), n);
  // Hair strands.
  for (int k = 0; k < 300; ++k) {
    const int x = rng.Int(0, kTile - 1), y = rng.Int(0, kTile - 1), len = rng.Int(8, 30);
    const double g = rng.Uniform(0.5, 1.6);
    const cv::Scalar c(std::min(255.0, 255 * hair.z() * g), std::min(255.0, 255 * hair.y() * g),
                       std::min(255.0, 255 * hair.x() * g));
    cv::line(o.tiles[kHair], {x, y}, {x + rng.Int(-4, 4), y + len}, c, 1, cv::LINE_AA);
  }
  return o;
}

// Paints a sweep's region: each texel takes the material at its (d, theta), sampled from the material's
// tile at the texel's atlas position (so the weave scale is the same everywhere).
void PaintRegion(const Sweep& s, const std::vector<Ring>& rings, const Region& reg, const Outfit& o,
                 cv::Mat* atlas) {
  const float total = rings.back().arc;
  size_t i = 0;
  for (int y = 0; y < reg.h; ++y) {
    const float arc = (static_cast<float>(y) + 0.5f) / static_cast<float>(reg.h) * total;
    while (i + 2 < rings.size() && rings[i + 1].arc < arc) ++i;
    const float t = (arc - rings[i].arc) / std::max(1e-6f, rings[i + 1].arc - rings[i].arc);
    const float d = rings[i].d + std::clamp(t, 0.0f, 1.0f) * (rings[i + 1].d - rings[i].d);
    for (int x = 0; x < reg.w; ++x) {
      const float theta = 2 * kPi * (static_cast<float>(x) + 0.5f) / static_cast<float>(reg.w);
      const Material mat = s.material(d, theta);
      const int ax = reg.x + x, ay = reg.y + y;
      cv::Vec3b c = o.tiles[mat].at<cv::Vec3b>(ay % kTile, ax % kTile);
      if (mat == kShirt && o.shirt_style == 2 &&
          std::fmod(d + 10.0f, o.stripe_period) < 0.4f * o.stripe_period)
        for (int k = 0; k < 3; ++k)
          c[k] = static_cast<uchar>(0.25f * c[k] + 0.75f * 255.0f * o.stripe_rgb[2 - k]);
      atlas->at<cv::Vec3b>(ay, ax) = c;
    }
  }
}

// Pixel of (d, theta) in a sweep's region.
cv::Point RegionPixel(const std::vector<Ring>& rings, const Region& reg, float d, float theta) {
  size_t i = 0;
  while (i + 2 < rings.size() && rings[i + 1].d < d) ++i;
  const float t = std::clamp((d - rings[i].d) / std::max(1e-6f, rings[i + 1].d - rings[i].d), 0.0f, 1.0f);
  const float arc = rings[i].arc + t * (rings[i + 1].arc - rings[i].arc);
  return {reg.x + static_cast<int>(theta / (2 * kPi) * static_cast<float>(reg.w)),
          reg.y + static_cast<int>(arc / rings.back().arc * static_cast<float>(reg.h))};
}

// The body's parts, in the order their sweeps are appended to the mesh (and so to its vertices).
enum Part : size_t { kTorso, kHead, kArmLeft, kArmRight, kLegLeft, kLegRight, kShoeLeft, kShoeRight, kParts };
using Parts = std::array<Sweep, kParts>;

// The humanoid's scale factors: lengths, girths, the build itself, and the tessellation level.
struct Proportions {
  float s, g, b;
  int q;
};

// The skeleton's joints: indices into Skeleton::names (sides 0 = left, 1 = right) and their rest
// positions in the model frame.
struct Joints {
  int pelvis = 0, spine = 0, chest = 0, neck = 0, head = 0;
  std::array<int, 2> upper{}, fore{}, hand{}, thigh{}, shin{}, foot{}, toe{};
  std::vector<V3> at;
};

Joints BuildSkeleton(const Proportions& pr, Skeleton* sk) {
  const float s = pr.s, g = pr.g, b = pr.b;
  Joints j;
  auto joint = [&](const std::string& name, int parent, const V3& p) {
    sk->names.push_back(name);
    sk->parents.push_back(parent);
    j.at.push_back(p);
    return static_cast<int>(sk->names.size()) - 1;
  };
  j.pelvis = joint("pelvis", -1, s * V3(0, 0, 0.97f));
  j.spine = joint("spine", j.pelvis, s * V3(-0.01f, 0, 1.05f));
  j.chest = joint("chest", j.spine, s * V3(-0.01f, 0, 1.22f));
  j.neck = joint("neck", j.chest, s * V3(-0.01f, 0, 1.475f));
  j.head = joint("head", j.neck, s * V3(0, 0, 1.55f));
  const float shoulder_y = s * (0.19f * b - 0.005f), hip_y = 0.095f * g - 0.01f * s;
  for (int side = 0; side < 2; ++side) {
    const float sy = side == 0 ? 1.0f : -1.0f;
    const std::string x = side == 0 ? "_l" : "_r";
    const V3 dir(0, sy * std::sin(kArmAngle), -std::cos(kArmAngle));
    const V3 shoulder(-0.005f * s, sy * shoulder_y, 1.415f * s);
    const int clav = joint("clavicle" + x, j.chest, V3(0, sy * 0.03f * s, 1.40f * s));
    j.upper[side] = joint("upper_arm" + x, clav, shoulder);
    j.fore[side] = joint("forearm" + x, j.upper[side], shoulder + 0.30f * s * dir);
    j.hand[side] = joint("hand" + x, j.fore[side], shoulder + 0.56f * s * dir);
  }
  for (int side = 0; side < 2; ++side) {
    const float sy = side == 0 ? 1.0f : -1.0f;
    const std::string x = side == 0 ? "_l" : "_r";
    j.thigh[side] = joint("thigh" + x, j.pelvis, V3(0, sy * hip_y, 0.91f * s));
    j.shin[side] = joint("shin" + x, j.thigh[side], V3(0, sy * hip_y, 0.50f * s));
    j.foot[side] = joint("foot" + x, j.shin[side], V3(0, sy * hip_y, 0.08f * s));
    j.toe[side] = joint("toe" + x, j.foot[side], V3(0.13f * s, sy * hip_y, 0));
  }
  for (size_t i = 0; i < j.at.size(); ++i) {
    const int p = sk->parents[i];
    Affine local = Affine::Identity(), inverse = Affine::Identity();
    local.translation() = p < 0 ? j.at[i] : V3(j.at[i] - j.at[static_cast<size_t>(p)]);
    inverse.translation() = -j.at[i];
    sk->rest_local.push_back(local);
    sk->joint_from_model.push_back(inverse);
  }
  return j;
}

const V3 kBack(-1, 0, 0), kUp(0, 0, 1);

// A sweep along `axis` from `origin`, e1 its first cross-section axis.
Sweep AlongAxis(const V3& origin, const V3& axis, const V3& e1) {
  Sweep w;
  w.origin = origin;
  w.axis = axis;
  w.e1 = e1;
  return w;
}

// A sweep's cap lengths and its tessellation: segments around the axis, rings along the body and on
// each cap, each times the detail level q.
void SetCapsAndRings(Sweep* w, float cap0, float cap1, int segments, int rings, int cap_rings, int q) {
  w->cap0 = cap0;
  w->cap1 = cap1;
  w->segments = segments * q;
  w->rings = rings * q;
  w->cap_rings = cap_rings * q;
}

// Torso with neck.
Sweep TorsoSweep(const Joints& j, const Proportions& pr) {
  const float s = pr.s, g = pr.g;
  Sweep t = AlongAxis(V3(0, 0, 0.90f * s), kUp, kBack);
  const std::array<std::array<float, 4>, 10> k = {{{0.90f, 0.115f, 0.175f, -0.015f},
                                                   {0.98f, 0.11f, 0.168f, -0.01f},
                                                   {1.06f, 0.097f, 0.148f, 0.0f},
                                                   {1.18f, 0.105f, 0.16f, 0.01f},
                                                   {1.31f, 0.112f, 0.175f, 0.01f},
                                                   {1.40f, 0.1f, 0.19f, -0.005f},
                                                   {1.45f, 0.085f, 0.15f, -0.01f},
                                                   {1.48f, 0.058f, 0.075f, -0.005f},
                                                   {1.50f, 0.052f, 0.055f, 0.0f},
                                                   {1.555f, 0.05f, 0.05f, 0.0f}}};
  for (const auto& r : k) t.keys.push_back({(r[0] - 0.90f) * s, r[1] * g, r[2] * g, V3(r[3] * s, 0, 0)});
  SetCapsAndRings(&t, 0.065f * s, 0.03f * s, 24, 25, 3, pr.q);
  t.chain = {j.pelvis, j.spine, j.chest, j.neck, j.head};
  for (float z : {1.05f, 1.22f, 1.48f, 1.55f}) t.bounds.push_back((z - 0.90f) * s);
  t.widths = {0.06f * s, 0.07f * s, 0.02f * s, 0.015f * s};
  t.material = [s](float d, float theta) {
    const float z = d / s + 0.90f;
    if (z < 0.995f) return kTrousers;
    if (z < 1.03f) return kBelt;
    return z > 1.475f - 0.03f * std::max(0.0f, -std::cos(theta)) ? kSkin : kShirt;
  };
  return t;
}

Sweep HeadSweep(const Joints& j, const Proportions& pr) {
  const float s = pr.s, b = pr.b;
  Sweep h = AlongAxis(V3(0, 0, 1.545f * s), kUp, kBack);
  const std::array<std::array<float, 4>, 5> k = {{{1.545f, 0.06f, 0.05f, 0.03f},
                                                  {1.58f, 0.085f, 0.068f, 0.015f},
                                                  {1.63f, 0.098f, 0.077f, 0.01f},
                                                  {1.68f, 0.1f, 0.08f, 0.0f},
                                                  {1.72f, 0.085f, 0.07f, -0.005f}}};
  const float hg = s * (0.85f + 0.15f * b);
  for (const auto& r : k) h.keys.push_back({(r[0] - 1.545f) * s, r[1] * hg, r[2] * hg, V3(r[3] * s, 0, 0)});
  SetCapsAndRings(&h, 0.025f * s, 0.03f * s, 20, 12, 2, pr.q);
  h.chain = {j.head};
  h.material = [s](float d, float theta) {
    const float f = (d / s + 0.025f) / 0.205f;          // 0 at the chin, 1 at the crown
    const float front = 0.5f - 0.5f * std::cos(theta);  // 0 back, 1 face
    return f > 0.32f + 0.5f * front * front ? kHair : kSkin;
  };
  return h;
}

// An arm with its hand; the shirt's sleeve reaches `sleeve` metres down it.
Sweep ArmSweep(const Joints& j, int side, const Proportions& pr, float sleeve) {
  const float s = pr.s, g = pr.g, b = pr.b;
  const float sy = side == 0 ? 1.0f : -1.0f;
  Sweep a = AlongAxis(j.at[static_cast<size_t>(j.upper[side])], V3(0, sy * std::sin(kArmAngle), -std::cos(kArmAngle)), kBack);
  const std::array<std::array<float, 3>, 12> k = {{{0.0f, 0.05f, 0.05f},
                                                   {0.05f, 0.048f, 0.05f},
                                                   {0.15f, 0.042f, 0.04f},
                                                   {0.28f, 0.036f, 0.036f},
                                                   {0.30f, 0.036f, 0.037f},
                                                   {0.36f, 0.038f, 0.04f},
                                                   {0.50f, 0.03f, 0.025f},
                                                   {0.555f, 0.026f, 0.022f},
                                                   {0.60f, 0.045f, 0.018f},
                                                   {0.66f, 0.047f, 0.016f},
                                                   {0.70f, 0.04f, 0.013f},
                                                   {0.72f, 0.035f, 0.011f}}};
  for (const auto& r : k) {
    const float girth = r[0] > 0.57f ? s * (0.9f + 0.1f * b) : g;  // hands grow less with build
    a.keys.push_back({r[0] * s, r[1] * girth, r[2] * girth, V3::Zero()});
  }
  SetCapsAndRings(&a, 0.05f * g, 0.03f * s, 10, 26, 2, pr.q);
  a.chain = {j.upper[side], j.fore[side], j.hand[side]};
  a.bounds = {0.30f * s, 0.56f * s};
  a.widths = {0.045f * s, 0.025f * s};
  a.material = [sleeve](float d, float) { return d < sleeve ? kShirt : kSkin; };
  return a;
}

Sweep LegSweep(const Joints& j, int side, const Proportions& pr) {
  const float s = pr.s, g = pr.g;
  Sweep l = AlongAxis(j.at[static_cast<size_t>(j.thigh[side])], -kUp, kBack);
  const std::array<std::array<float, 4>, 10> k = {{{0.0f, 0.08f, 0.08f, 0},
                                                   {0.10f, 0.077f, 0.08f, 0},
                                                   {0.25f, 0.066f, 0.068f, 0},
                                                   {0.37f, 0.055f, 0.055f, 0},
                                                   {0.41f, 0.052f, 0.05f, -0.005f},
                                                   {0.48f, 0.055f, 0.052f, 0.01f},
                                                   {0.55f, 0.058f, 0.053f, 0.015f},
                                                   {0.70f, 0.04f, 0.04f, 0.005f},
                                                   {0.80f, 0.034f, 0.034f, 0},
                                                   {0.83f, 0.033f, 0.033f, 0}}};
  for (const auto& r : k) l.keys.push_back({r[0] * s, r[1] * g, r[2] * g, V3(-r[3] * s, 0, 0)});
  SetCapsAndRings(&l, 0.08f * g, 0.035f * s, 14, 22, 2, pr.q);
  l.chain = {j.thigh[side], j.shin[side]};
  l.bounds = {0.41f * s};
  l.widths = {0.05f * s};
  l.material = [s](float d, float) { return d < 0.78f * s ? kTrousers : kSock; };
  return l;
}

Sweep ShoeSweep(const Joints& j, int side, const Proportions& pr) {
  const float s = pr.s, b = pr.b;
  const V3 ankle = j.at[static_cast<size_t>(j.foot[side])];
  Sweep f = AlongAxis(V3(ankle.x() - 0.035f * s, ankle.y(), 0), V3(1, 0, 0), -kUp);
  f.exponent = 3.0f;
  const float w = s * (0.9f + 0.1f * b);
  const std::array<std::array<float, 3>, 5> k = {{{-0.035f, 0.045f, 0.037f},
                                                  {0.0f, 0.055f, 0.042f},
                                                  {0.06f, 0.045f, 0.047f},
                                                  {0.13f, 0.028f, 0.05f},
                                                  {0.16f, 0.022f, 0.047f}}};
  for (const auto& r : k) f.keys.push_back({(r[0] + 0.035f) * s, r[1] * s, r[2] * w, V3(0, 0, r[1] * s)});
  SetCapsAndRings(&f, 0.03f * s, 0.035f * s, 10, 12, 2, pr.q);
  f.chain = {j.foot[side], j.toe[side]};
  f.bounds = {0.165f * s};
  f.widths = {0.02f * s};
  f.material = [](float, float theta) { return std::cos(theta) > 0.75f ? kSole : kShoe; };
  return f;
}

Parts BodyParts(const Joints& j, const Proportions& pr, const Outfit& outfit) {
  Parts parts;
  parts[kTorso] = TorsoSweep(j, pr);
  parts[kHead] = HeadSweep(j, pr);
  for (int side = 0; side < 2; ++side) {
    parts[kArmLeft + static_cast<size_t>(side)] = ArmSweep(j, side, pr, outfit.sleeve);
    parts[kLegLeft + static_cast<size_t>(side)] = LegSweep(j, side, pr);
    parts[kShoeLeft + static_cast<size_t>(side)] = ShoeSweep(j, side, pr);
  }
  return parts;
}

// The texture atlas: each part's rings and its region.
struct AtlasLayout {
  std::array<std::vector<Ring>, kParts> rings;
  std::array<Region, kParts> regions;
  int height = 0;
};

// One region per part, sized by its largest circumference and its profile length, packed on shelves
// (tallest first).
AtlasLayout LayOutAtlas(const Parts& parts) {
  AtlasLayout layout;
  for (size_t p = 0; p < parts.size(); ++p) {
    layout.rings[p] = MakeRings(parts[p]);
    float circumference = 0;
    for (const Ring& r : layout.rings[p]) {
      const float h = std::pow((r.r1 - r.r2) / std::max(1e-6f, r.r1 + r.r2), 2.0f);
      circumference =
          std::max(circumference, kPi * (r.r1 + r.r2) * (1 + 3 * h / (10 + std::sqrt(4 - 3 * h))));
    }
    layout.regions[p].w =
        std::min(kAtlasWidth - 2 * kPad, static_cast<int>(std::ceil(circumference * kTexelsPerMetre)));
    layout.regions[p].h = static_cast<int>(std::ceil(layout.rings[p].back().arc * kTexelsPerMetre));
  }
  std::vector<size_t> order(parts.size());
  for (size_t p = 0; p < order.size(); ++p) order[p] = p;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t x, size_t y) { return layout.regions[x].h > layout.regions[y].h; });
  int cx = 0, cy = 0, shelf = 0;
  for (size_t p : order) {
    Region& r = layout.regions[p];
    if (cx + r.w + 2 * kPad > kAtlasWidth) {
      cx = 0;
      cy += shelf;
      shelf = 0;
    }
    r.x = cx + kPad;
    r.y = cy + kPad;
    cx += r.w + 2 * kPad;
    shelf = std::max(shelf, r.h + 2 * kPad);
  }
  layout.height = (cy + shelf + 15) / 16 * 16;
  return layout;
}

// The torso's details: a chest print (shirt styles 0 and 3) and the belt buckle.
void DrawTorsoDetails(const AtlasLayout& layout, const Outfit& outfit, float s, Rng& rng, cv::Mat* atlas) {
  const Region& r = layout.regions[kTorso];
  const auto& rs = layout.rings[kTorso];
  if (outfit.shirt_style == 0 || outfit.shirt_style == 3) {
    const cv::Point a = RegionPixel(rs, r, (1.36f - 0.90f) * s, kPi - 0.55f);
    const cv::Point c = RegionPixel(rs, r, (1.17f - 0.90f) * s, kPi + 0.55f);
    const cv::Rect box(a, c);
    if (box.width >= 16 && box.height >= 16) {
      cv::Mat print;
      cv::flip(PosterTexture(box.size(), rng.Next()), print, 0);  // region rows run up the body
      print.copyTo((*atlas)(box));
    }
  }
  const cv::Point a = RegionPixel(rs, r, (1.025f - 0.90f) * s, kPi - 0.12f);
  const cv::Point c = RegionPixel(rs, r, (1.0f - 0.90f) * s, kPi + 0.12f);
  cv::rectangle(*atlas, a, c, cv::Scalar(170, 175, 180), 2);
}

// Eyes with brows, mouth and nose.
void DrawFace(const AtlasLayout& layout, float s, cv::Mat* atlas) {
  const Region& r = layout.regions[kHead];
  const auto& rs = layout.rings[kHead];
  const cv::Scalar dark(30, 30, 40), white(235, 235, 235), lips(70, 70, 150);
  for (float sy : {-1.0f, 1.0f}) {
    const cv::Point eye = RegionPixel(rs, r, 0.11f * s, kPi + sy * 0.33f);
    const int ew = std::max(3, static_cast<int>(0.016f * s * kTexelsPerMetre)), eh = std::max(2, ew / 2);
    cv::ellipse(*atlas, eye, {ew, eh}, 0, 0, 360, white, -1, cv::LINE_AA);
    cv::circle(*atlas, eye, eh, dark, -1, cv::LINE_AA);
    cv::line(*atlas, eye + cv::Point(-ew, 2 * eh + 2), eye + cv::Point(ew, 2 * eh + 3), dark, 3, cv::LINE_AA);
  }
  const cv::Point mouth = RegionPixel(rs, r, 0.045f * s, kPi);
  const int mw = static_cast<int>(0.022f * s * kTexelsPerMetre);
  cv::ellipse(*atlas, mouth, {mw, mw / 3}, 0, 0, 360, lips, -1, cv::LINE_AA);
  const cv::Point nose = RegionPixel(rs, r, 0.085f * s, kPi);
  cv::line(*atlas, nose + cv::Point(-3, 0), nose + cv::Point(3, 0), cv::Scalar(60, 70, 110), 2, cv::LINE_AA);
}

void DrawLaces(const AtlasLayout& layout, float s, cv::Mat* atlas) {
  for (size_t p : {kShoeLeft, kShoeRight}) {
    const Region& r = layout.regions[p];
    for (int k = 0; k < 5; ++k) {
      const float d = (0.04f + 0.018f * static_cast<float>(k)) * s;
      cv::line(*atlas, RegionPixel(layout.rings[p], r, d, kPi - 0.5f), RegionPixel(layout.rings[p], r, d, kPi + 0.5f),
               cv::Scalar(235, 235, 235), 2, cv::LINE_AA);
    }
  }
}

// Padding: regions wrap around horizontally (the seam) and repeat their edge rows vertically.
void PadRegions(const AtlasLayout& layout, cv::Mat* atlas) {
  for (const Region& r : layout.regions) {
    cv::Mat inner = (*atlas)(cv::Rect(r.x, r.y, r.w, r.h)).clone(), padded;
    cv::copyMakeBorder(inner, padded, 0, 0, kPad, kPad, cv::BORDER_WRAP);
    cv::copyMakeBorder(padded, padded, kPad, kPad, 0, 0, cv::BORDER_REPLICATE);
    padded.copyTo((*atlas)(cv::Rect(r.x - kPad, r.y - kPad, r.w + 2 * kPad, r.h + 2 * kPad)));
  }
}

}  // namespace

void HumanoidOptions::Check() const {
  if (!(height >= 1.0 && height <= 2.2))
    throw InputError("height = " + FormatNumber(height) + ": must be in [1.0, 2.2] m");
  if (!(build >= 0.7 && build <= 1.5))
    throw InputError("build = " + FormatNumber(build) + ": must be in [0.7, 1.5]");
  if (detail < 1 || detail > 4) throw InputError("detail = " + std::to_string(detail) + ": must be in 1..4");
}

SkinnedMesh MakeProceduralHumanoid(const HumanoidOptions& options) {
  options.Check();
  Proportions pr;
  pr.s = static_cast<float>(options.height / 1.75);  // lengths
  pr.g = pr.s * static_cast<float>(options.build);   // girths
  pr.b = static_cast<float>(options.build);
  pr.q = options.detail;
  SkinnedMesh m;
  const Joints joints = BuildSkeleton(pr, &m.skeleton);
  const Outfit outfit = MakeOutfit(options.seed, pr.s);
  const Parts parts = BodyParts(joints, pr, outfit);

  const AtlasLayout layout = LayOutAtlas(parts);
  cv::Mat atlas(layout.height, kAtlasWidth, CV_8UC3, cv::Scalar(128, 128, 128));
  for (size_t p = 0; p < parts.size(); ++p) {
    AppendSweep(parts[p], layout.rings[p], layout.regions[p], &m);
    PaintRegion(parts[p], layout.rings[p], layout.regions[p], outfit, &atlas);
  }
  for (auto& uv : m.bind.uvs) uv.y() /= static_cast<float>(layout.height);

  // Details drawn over the materials: chest print, belt buckle, face, laces.
  Rng rng(Hash64(options.seed ^ 0x64657461696cull));
  DrawTorsoDetails(layout, outfit, pr.s, rng, &atlas);
  DrawFace(layout, pr.s, &atlas);
  DrawLaces(layout, pr.s, &atlas);
  PadRegions(layout, &atlas);
  ComputeNormals(&m.bind);
  m.texture = Texture::FromImage(atlas);
  return m;
}

}  // namespace doe::sim
