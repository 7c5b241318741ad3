#include "sim/people/human_motion.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "core/error.h"
#include "core/text.h"
#include "sim/world/procedural_textures.h"

namespace doe::sim {
namespace {

using V3 = Eigen::Vector3f;
using M3 = Eigen::Matrix3f;
constexpr float kPi = 3.14159265358979f;
constexpr float kDeg = kPi / 180.0f;

M3 Rx(float a) { return Eigen::AngleAxisf(a, V3::UnitX()).toRotationMatrix(); }
M3 Ry(float a) { return Eigen::AngleAxisf(a, V3::UnitY()).toRotationMatrix(); }
M3 Rz(float a) { return Eigen::AngleAxisf(a, V3::UnitZ()).toRotationMatrix(); }
// Foot pitch, toes up for a > 0.
M3 Pitch(float a) { return Ry(-a); }

void Range(const char* field, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi))
    throw InputError(std::string(field) + " = " + FormatNumber(v) + ": must be in [" + FormatNumber(lo) + ", " + FormatNumber(hi) + "]");
}

// A smooth pseudo-random signal in about [-1, 1]: a sum of four seeded sines around `rate` Hz.
class Wobble {
 public:
  Wobble() = default;
  Wobble(Rng& rng, double rate) {
    float sum = 0;
    for (int k = 0; k < 4; ++k) {
      f_[k] = static_cast<float>(2 * M_PI * rate * rng.Uniform(0.5, 1.7));
      p_[k] = static_cast<float>(rng.Uniform(0, 2 * M_PI));
      a_[k] = static_cast<float>(rng.Uniform(0.5, 1.0));
      sum += a_[k];
    }
    for (float& a : a_) a *= 1.6f / sum;
  }
  float operator()(double t) const {
    float v = 0;
    for (int k = 0; k < 4; ++k) v += a_[k] * static_cast<float>(std::sin(f_[k] * t + p_[k]));
    return std::clamp(v, -1.0f, 1.0f);
  }

 private:
  std::array<float, 4> f_{}, p_{}, a_{};
};

// Joint indices and the rest geometry the motions rely on.
struct Rig {
  int pelvis = 0, spine = 0, chest = 0, neck = 0, head = 0;
  std::array<int, 2> clav{}, upper{}, fore{}, hand{}, thigh{}, shin{}, foot{}, toe{};
  AffineVector rest;
  float thigh_len = 0, shin_len = 0, ankle_h = 0, heel = 0, ball = 0;  // heel/ball: x from the ankle
  std::array<float, 2> arm_angle{};  // rest angle of each arm from hanging straight down
  std::array<V3, 2> elbow_axis;      // rotation axis that bends the elbow forward
};

Rig MakeRig(const Skeleton& sk) {
  sk.Check();
  auto find = [&](const std::string& name) {
    const int j = sk.Find(name);
    if (j < 0)
      throw InputError("skeleton: no joint '" + name +
                       "' (the humanoid motions need the joints of "
                       "MakeProceduralHumanoid)");
    return j;
  };
  Rig r;
  r.pelvis = find("pelvis");
  r.spine = find("spine");
  r.chest = find("chest");
  r.neck = find("neck");
  r.head = find("head");
  for (int s = 0; s < 2; ++s) {
    const std::string x = s == 0 ? "_l" : "_r";
    r.clav[s] = find("clavicle" + x);
    r.upper[s] = find("upper_arm" + x);
    r.fore[s] = find("forearm" + x);
    r.hand[s] = find("hand" + x);
    r.thigh[s] = find("thigh" + x);
    r.shin[s] = find("shin" + x);
    r.foot[s] = find("foot" + x);
    r.toe[s] = find("toe" + x);
  }
  r.rest = sk.rest_local;
  for (size_t j = 0; j < sk.size(); ++j)
    if (!r.rest[j].linear().isIdentity(1e-4f))
      throw InputError("skeleton: joint '" + sk.names[j] +
                       "' has a rest rotation; the humanoid motions need "
                       "identity rest rotations");
  const AffineVector global = ForwardKinematics(sk, sk.rest_local);
  auto pos = [&](int j) -> V3 { return global[static_cast<size_t>(j)].translation(); };
  const V3 knee = r.rest[static_cast<size_t>(r.shin[0])].translation();
  const V3 ankle = r.rest[static_cast<size_t>(r.foot[0])].translation();
  if (std::abs(knee.x()) + std::abs(knee.y()) > 1e-3f * knee.norm() || knee.z() >= 0 ||
      std::abs(ankle.x()) + std::abs(ankle.y()) > 1e-3f * ankle.norm() || ankle.z() >= 0)
    throw InputError("skeleton: the humanoid motions need straight vertical legs at rest");
  r.thigh_len = knee.norm();
  r.shin_len = ankle.norm();
  r.ankle_h = pos(r.foot[0]).z();
  r.ball = pos(r.toe[0]).x() - pos(r.foot[0]).x();
  r.heel = -0.35f * r.ball;
  if (r.ankle_h <= 0 || r.ball <= 0 || std::abs(pos(r.toe[0]).z()) > 0.01f * r.ankle_h + 1e-4f)
    throw InputError(
        "skeleton: the humanoid motions need the ankle above the sole and the toe joint on it, ahead");
  for (int s = 0; s < 2; ++s) {
    const V3 a = (pos(r.hand[s]) - pos(r.upper[s])).normalized();
    r.arm_angle[s] = std::atan2(std::abs(a.y()), -a.z());
    r.elbow_axis[s] = a.cross(V3::UnitX()).normalized();
  }
  return r;
}

void Reset(const Rig& r, AffineVector* local) {
  local->resize(r.rest.size());
  std::copy(r.rest.begin(), r.rest.end(), local->begin());
}

void SetRotation(AffineVector* local, int j, const M3& rotation) {
  (*local)[static_cast<size_t>(j)].linear() = rotation;
}

// The global rotation of a limb segment pointing along `dir` (rest: along -z), its y axis as close to
// `lateral` as possible.
M3 LimbFrame(const V3& dir, const V3& lateral) {
  const V3 z = -dir.normalized();
  const V3 y = (lateral - lateral.dot(z) * z).normalized();
  M3 m;
  m.col(0) = y.cross(z);
  m.col(1) = y;
  m.col(2) = z;
  return m;
}

// Writes a leg's local rotations from global segment directions and the foot's global rotation.
void SetLeg(const Rig& r, int s, const M3& pelvis_rot, const V3& thigh_dir, const V3& shin_dir,
            const M3& foot_rot, float toe, AffineVector* local) {
  const V3 lateral = pelvis_rot.col(1);
  const M3 thigh = LimbFrame(thigh_dir, lateral), shin = LimbFrame(shin_dir, lateral);
  SetRotation(local, r.thigh[s], pelvis_rot.transpose() * thigh);
  SetRotation(local, r.shin[s], thigh.transpose() * shin);
  SetRotation(local, r.foot[s], shin.transpose() * foot_rot);
  SetRotation(local, r.toe[s], Pitch(toe));
}

// Two-bone inverse kinematics: puts the ankle of leg s at `ankle` (model frame), knee forward.
void SolveLeg(const Rig& r, int s, const Affine& pelvis, const V3& ankle, const M3& foot_rot, float toe,
              AffineVector* local) {
  const V3 hip = pelvis * r.rest[static_cast<size_t>(r.thigh[s])].translation();
  const float l1 = r.thigh_len, l2 = r.shin_len;
  const V3 d = ankle - hip;
  const float dist = std::clamp(d.norm(), 0.3f * (l1 + l2), 0.9999f * (l1 + l2));
  const V3 dh = d.normalized();
  const V3 f = pelvis.linear().col(0);
  const V3 fp = (f - f.dot(dh) * dh).normalized();
  const float ca = std::clamp((l1 * l1 + dist * dist - l2 * l2) / (2 * l1 * dist), -1.0f, 1.0f);
  const V3 thigh_dir = ca * dh + std::sqrt(1 - ca * ca) * fp;
  const V3 shin_dir = (dist * dh - l1 * thigh_dir).normalized();
  SetLeg(r, s, pelvis.linear(), thigh_dir, shin_dir, foot_rot, toe, local);
}

// Arm hanging `hang` radians out from vertical, swung forward by `swing`, elbow bent by `elbow`.
void SetArm(const Rig& r, int s, float hang, float swing, float abduct, float elbow, AffineVector* local) {
  const float sign = s == 0 ? -1.0f : 1.0f;
  SetRotation(local, r.upper[s], Ry(-swing) * Rx(sign * (r.arm_angle[s] - hang - abduct)));
  SetRotation(local, r.fore[s], Eigen::AngleAxisf(elbow, r.elbow_axis[s]).toRotationMatrix());
}

Affine Pose(const V3& t, const M3& rot) {
  Affine a = Affine::Identity();
  a.linear() = rot;
  a.translation() = t;
  return a;
}

// ---- Walking -----------------------------------------------------------------------------------

struct FootState {
  float x = 0, z = 0, pitch = 0, toe = 0;
  FootState operator-(const FootState& o) const { return {x - o.x, z - o.z, pitch - o.pitch, toe - o.toe}; }
  FootState operator*(float k) const { return {x * k, z * k, pitch * k, toe * k}; }
  FootState operator+(const FootState& o) const { return {x + o.x, z + o.z, pitch + o.pitch, toe + o.toe}; }
};

class Walk : public Animation {
 public:
  Walk(const Skeleton& sk, const WalkOptions& o) : r_(MakeRig(sk)), o_(o) {
    o.Check();
    period_ = o.stride / o.speed;
    beta_ = static_cast<float>(o.stance_fraction);
    stride_ = static_cast<float>(o.stride);
    a_end_ = 0.12f * beta_;
    b_start_ = 0.62f * beta_;
    const float leg = r_.thigh_len + r_.shin_len, reach = 0.995f * leg;
    // Heel-strike position: the one that lets the pelvis stay highest over the stance.
    float best = -1e9f;
    for (float x = -0.5f * leg; x < 0.8f * leg; x += 0.002f * leg) {
      x_hs_ = x;
      float worst = 1e9f;
      for (int i = 0; i <= 32; ++i) {
        const FootState f = Stance(beta_ * static_cast<float>(i) / 32);
        worst = std::min(worst, f.z + std::sqrt(std::max(0.0f, reach * reach - f.x * f.x)) -
                                    (reach * reach < f.x * f.x ? 10.0f : 0.0f));
      }
      if (worst > best) best = worst, x_best_ = x;
    }
    x_hs_ = x_best_;
    const float e = 1e-4f;
    p0_ = Stance(beta_);
    m0_ = (Stance(beta_) - Stance(beta_ - e)) * (1 / e);
    p1_ = Stance(0);
    m1_ = (Stance(e) - Stance(0)) * (1 / e);
    m1_.toe = 0;
    // Pelvis height: as high as the legs allow, smoothed.
    const float rest_z = r_.rest[static_cast<size_t>(r_.pelvis)].translation().z();
    const float top = rest_z - 0.015f * leg;
    std::array<float, kTable> limit{};
    for (int i = 0; i < kTable; ++i) {
      const float phi = static_cast<float>(i) / kTable;
      const M3 rot = PelvisRotation(phi);
      limit[i] = top;
      for (int s = 0; s < 2; ++s) {
        const FootState f = Foot(Wrap(phi + 0.5f * static_cast<float>(s)));
        const V3 off = rot * r_.rest[static_cast<size_t>(r_.thigh[s])].translation();
        const float dx = f.x - off.x(), dy = AnkleY(s) - Sway(phi) - off.y();
        const float q = reach * reach - dx * dx - dy * dy;
        if (q <= 0)
          throw InputError("stride = " + FormatNumber(o.stride) + ": too long for legs of " + FormatNumber(leg) +
                           " m at stance_fraction " + FormatNumber(o.stance_fraction));
        limit[i] = std::min(limit[i], f.z - off.z() + std::sqrt(q) - 0.003f);
      }
      height_[i] = limit[i];
    }
    for (int pass = 0; pass < 6; ++pass) {
      std::array<float, kTable> next{};
      for (int i = 0; i < kTable; ++i)
        next[i] = 0.25f * height_[(i + kTable - 1) % kTable] + 0.5f * height_[i] +
                  0.25f * height_[(i + 1) % kTable];
      height_ = next;
    }
    for (int i = 0; i < kTable; ++i) height_[i] = std::min(height_[i], limit[i] + 0.002f);
    if (*std::min_element(height_.begin(), height_.end()) < rest_z - 0.25f * leg)
      throw InputError("stride = " + FormatNumber(o.stride) + ": too long for legs of " + FormatNumber(leg) + " m");
  }

  double Duration() const override { return period_; }

  void LocalPose(double t, AffineVector* local) const override {
    Reset(r_, local);
    const float phi = Wrap(static_cast<float>(t / period_ - std::floor(t / period_)));
    const float bob = static_cast<float>(o_.bob);
    const M3 pelvis_rot = PelvisRotation(phi);
    const Affine pelvis = Pose(V3(0, Sway(phi), Height(phi)), pelvis_rot);
    (*local)[static_cast<size_t>(r_.pelvis)] = pelvis;
    for (int s = 0; s < 2; ++s) {
      const FootState f = Foot(Wrap(phi + 0.5f * static_cast<float>(s)));
      SolveLeg(r_, s, pelvis, V3(f.x, AnkleY(s), f.z), Pitch(f.pitch), f.toe, local);
    }
    const float yaw = Yaw(phi), roll = Roll(phi), c = std::cos(2 * kPi * phi);
    SetRotation(local, r_.spine, Rz(-0.8f * yaw) * Rx(-0.5f * roll) * Ry(2 * kDeg));
    SetRotation(local, r_.chest,
                Rz(-0.8f * yaw) * Rx(-0.5f * roll) * Ry(bob * 1.0f * kDeg * std::cos(4 * kPi * phi)));
    SetRotation(local, r_.neck, Rz(0.3f * yaw));
    SetRotation(local, r_.head, Rz(0.3f * yaw) * Ry(-2 * kDeg));
    const float swing = static_cast<float>(o_.arm_swing_deg) * kDeg;
    for (int s = 0; s < 2; ++s) {
      const float sw = (s == 0 ? -1.0f : 1.0f) * swing * c;
      SetArm(r_, s, 6 * kDeg, sw, 0, 15 * kDeg + 0.4f * (sw + swing), local);
    }
  }

 private:
  static constexpr int kTable = 128;
  static float Wrap(float phi) { return phi - std::floor(phi); }
  float AnkleY(int s) const { return r_.rest[static_cast<size_t>(r_.thigh[s])].translation().y(); }
  float Yaw(float phi) const { return -4 * kDeg * static_cast<float>(o_.bob) * std::cos(2 * kPi * phi); }
  float Roll(float phi) const {
    return -3 * kDeg * static_cast<float>(o_.bob) * std::sin(2 * kPi * (phi - 0.55f));
  }
  float Sway(float phi) const {
    return 0.02f * static_cast<float>(o_.bob) * std::sin(2 * kPi * (phi - 0.05f));
  }
  M3 PelvisRotation(float phi) const { return Rz(Yaw(phi)) * Rx(Roll(phi)); }

  // Periodic Catmull-Rom through the pelvis height table.
  float Height(float phi) const {
    const float u = phi * kTable;
    const int i = static_cast<int>(std::floor(u)) % kTable;
    const float t = u - std::floor(u);
    auto h = [&](int k) { return height_[static_cast<size_t>((k + kTable) % kTable)]; };
    const float p0 = h(i - 1), p1 = h(i), p2 = h(i + 1), p3 = h(i + 2);
    return 0.5f * (2 * p1 + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t * t +
                   (-p0 + 3 * p1 - 3 * p2 + p3) * t * t * t);
  }

  // A point of the foot's sole plane (x from the ankle at height 0) placed at `pivot` with pitch p: the
  // ankle.
  FootState Pivot(float pivot_x, float q_x, float p) const {
    const float qz = -r_.ankle_h, c = std::cos(p), s = std::sin(p);
    return {pivot_x - (q_x * c - qz * s), -(q_x * s + qz * c), p, 0};
  }

  // Stance, phi in [0, beta]: heel strike, foot flat, push-off about the ball; the foot moves back at -speed.
  FootState Stance(float phi) const {
    const float back = stride_ * phi, th = 15 * kDeg, tt = 45 * kDeg;
    if (phi < a_end_) {
      const float u = 1 - phi / a_end_;
      return Pivot(x_hs_ - back, r_.heel, th * u * u);
    }
    if (phi <= b_start_) return Pivot(x_hs_ - back, r_.heel, 0);
    const float u = (phi - b_start_) / (beta_ - b_start_);
    FootState f = Pivot(x_hs_ + r_.ball - r_.heel - back, r_.ball, -tt * u * u);
    f.toe = tt * u * u;
    return f;
  }

  FootState Foot(float phi) const {
    if (phi <= beta_) return Stance(phi);
    const float u = (phi - beta_) / (1 - beta_), k = 1 - beta_;
    const float u2 = u * u, u3 = u2 * u;
    FootState f = p0_ * (2 * u3 - 3 * u2 + 1) + m0_ * (k * (u3 - 2 * u2 + u)) + p1_ * (-2 * u3 + 3 * u2) +
                  m1_ * (k * (u3 - u2));
    const float lift = std::sin(kPi * u);
    f.z += static_cast<float>(o_.foot_lift) * lift * lift;
    return f;
  }

  Rig r_;
  WalkOptions o_;
  double period_ = 1;
  float beta_ = 0.6f, stride_ = 1.4f, a_end_ = 0, b_start_ = 0, x_hs_ = 0, x_best_ = 0;
  FootState p0_, m0_, p1_, m1_;
  std::array<float, kTable> height_{};
};

// ---- Standing ----------------------------------------------------------------------------------

class Stand : public Animation {
 public:
  Stand(const Skeleton& sk, const StandOptions& o) : r_(MakeRig(sk)), o_(o) {
    o.Check();
    Rng rng(Hash64(o.seed ^ 0x7374616e64ull));
    for (auto& w : w_) w = Wobble(rng, 0.12);
    breath_phase_ = static_cast<float>(rng.Uniform(0, 2 * M_PI));
  }
  double Duration() const override { return 0; }

  void LocalPose(double t, AffineVector* local) const override {
    Reset(r_, local);
    const float a = static_cast<float>(o_.idle_amplitude);
    const float turn = static_cast<float>(std::fmod(o_.turn_deg_per_s * t, 360.0)) * kDeg;
    const float rest_z = r_.rest[static_cast<size_t>(r_.pelvis)].translation().z();
    const M3 yaw = Rz(turn);
    const float shift = 0.018f * a * w_[0](t);
    const M3 pelvis_rot = yaw * Rx(-1.5f * kDeg * a * w_[0](t)) * Rz(1.5f * kDeg * a * w_[1](t));
    const Affine pelvis =
        Pose(yaw * V3(0.005f * a * w_[1](t), shift, 0) + V3(0, 0, rest_z - 0.012f), pelvis_rot);
    (*local)[static_cast<size_t>(r_.pelvis)] = pelvis;
    for (int s = 0; s < 2; ++s) {
      const V3 ankle(0, r_.rest[static_cast<size_t>(r_.thigh[s])].translation().y(), r_.ankle_h);
      SolveLeg(r_, s, pelvis, yaw * ankle, yaw, 0, local);
    }
    const float breath = std::sin(2 * kPi * static_cast<float>(t) / 4.2f + breath_phase_);
    const M3 counter = (pelvis_rot.transpose() * yaw);
    SetRotation(local, r_.spine, counter * Ry(0.4f * kDeg * a * breath));
    SetRotation(local, r_.chest, Ry(-0.8f * kDeg * a * breath));
    SetRotation(local, r_.neck, Rz(4 * kDeg * a * w_[2](t)));
    SetRotation(local, r_.head, Rz(8 * kDeg * a * w_[2](t)) * Ry(4 * kDeg * a * w_[3](t)));
    for (int s = 0; s < 2; ++s)
      SetArm(r_, s, 5 * kDeg, 2 * kDeg * a * w_[4 + s](t), 0, 10 * kDeg + 3 * kDeg * a * w_[6 + s](t), local);
  }

 private:
  Rig r_;
  StandOptions o_;
  std::array<Wobble, 8> w_;
  float breath_phase_ = 0;
};

// ---- Sitting -----------------------------------------------------------------------------------

class Sit : public Animation {
 public:
  Sit(const Skeleton& sk, const SitOptions& o) : r_(MakeRig(sk)), o_(o) {
    o.Check();
    Rng rng(Hash64(o.seed ^ 0x736974ull));
    for (auto& w : gesture_) w = Wobble(rng, o.talk_rate_hz);
    for (auto& w : head_) w = Wobble(rng, o.talk_rate_hz);
    envelope_ = Wobble(rng, 0.1);
    turn_ = Wobble(rng, 0.25 * o.talk_rate_hz);
    breath_phase_ = static_cast<float>(rng.Uniform(0, 2 * M_PI));
  }
  double Duration() const override { return 0; }

  void LocalPose(double t, AffineVector* local) const override {
    Reset(r_, local);
    const M3 pelvis_rot = Ry(-5 * kDeg);
    const V3 hips = 0.5f * (r_.rest[static_cast<size_t>(r_.thigh[0])].translation() +
                            r_.rest[static_cast<size_t>(r_.thigh[1])].translation());
    const V3 target(0, 0, static_cast<float>(o_.seat_height + o_.thigh_clearance));
    const Affine pelvis = Pose(target - pelvis_rot * hips, pelvis_rot);
    (*local)[static_cast<size_t>(r_.pelvis)] = pelvis;
    for (int s = 0; s < 2; ++s) {
      const float splay = (s == 0 ? 6.0f : -6.0f) * kDeg;
      const V3 hip = pelvis * r_.rest[static_cast<size_t>(r_.thigh[s])].translation();
      const float l2 = r_.shin_len, drop = std::clamp((hip.z() - r_.ankle_h - l2) / r_.thigh_len, 0.0f, 0.5f);
      const float slope = std::asin(drop);  // thighs slope down when the lower legs cannot reach the floor
      const V3 forward(std::cos(slope) * std::cos(splay), std::cos(slope) * std::sin(splay), -drop);
      const V3 level(std::cos(splay), std::sin(splay), 0);
      const V3 knee = hip + r_.thigh_len * forward;
      const float dz = knee.z() - r_.ankle_h;
      const V3 shin =
          dz >= l2 ? V3(0, 0, -1) : V3(std::sqrt(l2 * l2 - dz * dz) / l2 * level - dz / l2 * V3::UnitZ());
      SetLeg(r_, s, pelvis_rot, forward, shin, Rz(splay), 0, local);
    }
    const float breath = std::sin(2 * kPi * static_cast<float>(t) / 4.0f + breath_phase_);
    SetRotation(local, r_.spine, Ry(5 * kDeg + 0.3f * kDeg * breath));
    SetRotation(local, r_.chest, Ry(-0.5f * kDeg * breath));
    const float h = static_cast<float>(o_.head_amplitude);
    const float nod = 8 * kDeg * h * head_[0](t), turn = 15 * kDeg * h * turn_(t),
                tilt = 3 * kDeg * h * head_[1](t);
    SetRotation(local, r_.neck, Rz(0.4f * turn) * Ry(0.4f * nod));
    SetRotation(local, r_.head, Rz(0.6f * turn) * Ry(0.6f * nod) * Rx(tilt));
    const float g = static_cast<float>(o_.gesture_amplitude) * (0.65f + 0.35f * envelope_(t));
    for (int s = 0; s < 2; ++s) {
      const Wobble* w = &gesture_[static_cast<size_t>(4 * s)];
      SetArm(r_, s, 8 * kDeg, 25 * kDeg + 12 * kDeg * g * w[0](t), 8 * kDeg * g * w[1](t),
             85 * kDeg + 25 * kDeg * g * w[2](t), local);
      const V3 axis = r_.rest[static_cast<size_t>(r_.hand[s])].translation().normalized();
      SetRotation(local, r_.hand[s],
                  Eigen::AngleAxisf(30 * kDeg * g * w[3](t), axis).toRotationMatrix() *
                      Eigen::AngleAxisf(20 * kDeg * g * w[1](t + 0.7), r_.elbow_axis[s]).toRotationMatrix());
    }
  }

 private:
  Rig r_;
  SitOptions o_;
  std::array<Wobble, 8> gesture_;
  std::array<Wobble, 2> head_;
  Wobble envelope_, turn_;
  float breath_phase_ = 0;
};

}  // namespace

void WalkOptions::Check() const {
  Range("speed", speed, 0.2, 3.0);
  Range("stride", stride, 0.3, 2.5);
  Range("arm_swing_deg", arm_swing_deg, 0, 60);
  Range("stance_fraction", stance_fraction, 0.5, 0.75);
  Range("foot_lift", foot_lift, 0, 0.2);
  Range("bob", bob, 0, 2);
}

void StandOptions::Check() const {
  Range("turn_deg_per_s", turn_deg_per_s, -180, 180);
  Range("idle_amplitude", idle_amplitude, 0, 3);
}

void SitOptions::Check() const {
  Range("seat_height", seat_height, 0.3, 0.7);
  Range("thigh_clearance", thigh_clearance, 0, 0.2);
  Range("gesture_amplitude", gesture_amplitude, 0, 3);
  Range("head_amplitude", head_amplitude, 0, 3);
  Range("talk_rate_hz", talk_rate_hz, 0.05, 5);
}

std::unique_ptr<Animation> MakeWalkAnimation(const Skeleton& skeleton, const WalkOptions& options) {
  options.Check();
  return std::make_unique<Walk>(skeleton, options);
}

std::unique_ptr<Animation> MakeStandAnimation(const Skeleton& skeleton, const StandOptions& options) {
  options.Check();
  return std::make_unique<Stand>(skeleton, options);
}

std::unique_ptr<Animation> MakeSitAnimation(const Skeleton& skeleton, const SitOptions& options) {
  options.Check();
  return std::make_unique<Sit>(skeleton, options);
}

}  // namespace doe::sim
