// Properties of the trajectory metrics and files (core/metrics.h, core/trajectory.h,
// core/association.h) on generated trajectories: smooth motions with noise, gaps and TUM-like stamps.
// A failing case writes gt.txt and est.txt (and the `doe eval` command line that shows the figures)
// under build/property-failures/<test>/.
#include <algorithm>
#include <cmath>

#include "core/association.h"
#include "core/error.h"
#include "core/metrics.h"
#include "core/trajectory.h"
#include "tests/property/generators.h"
#include "tests/property/property.h"

namespace doe::property {
namespace {

// Fails the property with `message`, leaving the two trajectories and a command that evaluates them.
[[noreturn]] void FailWith(const Trajectory& gt, const Trajectory& est, const std::string& eval_args,
                           const std::string& message) {
  const auto g = WriteCounterexample("gt.txt", FormatTumTrajectory(gt));
  const auto e = WriteCounterexample("est.txt", FormatTumTrajectory(est));
  WriteCounterexample("reproduce.sh", std::string(DOE_BINARY) + " eval " + g.string() + " " + e.string() + " " + eval_args + "\n");
  RC_FAIL(message + " (counterexample: " + g.parent_path().string() + ")");
}

bool Near(double a, double b, double tolerance) { return std::abs(a - b) <= tolerance * (1.0 + std::abs(b)); }

std::string Figures(double a, double b) {
  std::ostringstream s;
  s.precision(17);
  s << a << " against " << b;
  return s.str();
}

// The ATE of any trajectory against itself is zero, under every alignment.
DOE_PROPERTY(EvalProperty, AteOfATrajectoryAgainstItselfIsZero, 100, ()) {
  const Trajectory t = MakeTrajectory(*Motion());
  bool still = true;
  for (const Pose& p : t.poses) still = still && p.translation() == t.poses.front().translation();
  for (Alignment a : {Alignment::kSe3, Alignment::kSim3, Alignment::kNone}) {
    AteOptions o;
    o.alignment = a;
    if (a == Alignment::kSim3 && still) {  // no scale to estimate: an error, not NaN
      RC_ASSERT_THROWS_AS(ComputeAte(t, t, o), InputError);
      continue;
    }
    const AteResult r = ComputeAte(t, t, o);
    if (!(r.stats.rmse <= 1e-9) || r.matches.size() != t.size())
      FailWith(t, t, std::string("--align ") + AlignmentName(a),
               std::string("ATE ") + AlignmentName(a) + " of a trajectory against itself: " +
                   Figures(r.stats.rmse, 0) + " over " + std::to_string(r.matches.size()) + " of " +
                   std::to_string(t.size()) + " poses");
  }
}

// se3 / sim3 alignment absorbs any rigid motion of the estimate: the ATE does not change.
DOE_PROPERTY(EvalProperty, AteIsInvariantToARigidMotionOfTheEstimate, 100, ()) {
  MotionSpec spec = *Motion();
  const Trajectory gt = MakeTrajectory(spec);
  spec.noise = *Real(0.001, 0.05, 49);
  const Trajectory est = MakeTrajectory(spec);
  const Pose w = *RigidMotion();
  for (Alignment a : {Alignment::kSe3, Alignment::kSim3}) {
    AteOptions o;
    o.alignment = a;
    const double before = ComputeAte(gt, est, o).stats.rmse;
    const double after = ComputeAte(gt, Transformed(est, w), o).stats.rmse;
    if (!Near(after, before, 1e-7))
      FailWith(gt, Transformed(est, w), std::string("--align ") + AlignmentName(a),
               std::string("ATE ") + AlignmentName(a) + " after moving the estimate rigidly: " + Figures(after, before));
  }
}

// Moving the whole world (ground truth and estimate alike) changes neither the ATE nor the RPE.
DOE_PROPERTY(EvalProperty, AteAndRpeAreInvariantToARigidMotionOfTheWorld, 100, ()) {
  MotionSpec spec = *Motion();
  const Trajectory gt = MakeTrajectory(spec);
  spec.noise = *Real(0.001, 0.05, 49);
  const Trajectory est = MakeTrajectory(spec);
  const Pose w = *RigidMotion();
  const Trajectory gt_w = Transformed(gt, w), est_w = Transformed(est, w);
  for (Alignment a : {Alignment::kSe3, Alignment::kSim3, Alignment::kNone}) {
    AteOptions o;
    o.alignment = a;
    const double before = ComputeAte(gt, est, o).stats.rmse, after = ComputeAte(gt_w, est_w, o).stats.rmse;
    if (!Near(after, before, 1e-7))
      FailWith(gt_w, est_w, std::string("--align ") + AlignmentName(a),
               std::string("ATE ") + AlignmentName(a) + " of the moved world: " + Figures(after, before));
  }
  RpeOptions r;
  r.unit = DeltaUnit::kFrames;
  const RpeResult before = ComputeRpe(gt, est, r), after = ComputeRpe(gt_w, est_w, r);
  if (!Near(after.translation.rmse, before.translation.rmse, 1e-7) ||
      !(std::abs(after.rotation_deg.rmse - before.rotation_deg.rmse) <= 1e-5 + 1e-6 * before.rotation_deg.rmse))  // arccos
    FailWith(gt_w, est_w, "--delta 1 --delta-unit f",
             "RPE of the moved world: translation " + Figures(after.translation.rmse, before.translation.rmse) +
                 ", rotation " + Figures(after.rotation_deg.rmse, before.rotation_deg.rmse));
}

// An estimate whose clock runs `offset` seconds behind gives the same ATE and RPE once the offset is
// given (`doe eval --offset`): the same poses are associated.
DOE_PROPERTY(EvalProperty, AnOffsetCompensatesAShiftedClock, 100, ()) {
  MotionSpec spec = *Motion();
  const Trajectory gt = MakeTrajectory(spec);
  spec.noise = *Real(0.0, 0.05, 50);
  const Trajectory est = MakeTrajectory(spec);
  const double offset = *Symmetric(100.0, 10000);
  const Trajectory late = Transformed(est, Pose::Identity(), -offset);
  AteOptions shifted;
  shifted.offset = offset;
  const AteResult ate = ComputeAte(gt, est), ate_late = ComputeAte(gt, late, shifted);
  RpeOptions r;
  r.unit = DeltaUnit::kFrames;
  const RpeResult rpe = ComputeRpe(gt, est, r);
  r.offset = offset;
  const RpeResult rpe_late = ComputeRpe(gt, late, r);
  const std::string args = "--offset " + std::to_string(offset);
  if (ate_late.matches.size() != ate.matches.size() || !Near(ate_late.stats.rmse, ate.stats.rmse, 1e-9))
    FailWith(gt, late, args, "ATE with --offset: " + Figures(ate_late.stats.rmse, ate.stats.rmse) + " over " +
                                 std::to_string(ate_late.matches.size()) + " against " +
                                 std::to_string(ate.matches.size()) + " pairs");
  if (rpe_late.pairs.size() != rpe.pairs.size() || !Near(rpe_late.translation.rmse, rpe.translation.rmse, 1e-9))
    FailWith(gt, late, args + " --delta-unit f",
             "RPE with --offset: " + Figures(rpe_late.translation.rmse, rpe.translation.rmse));
}

// A constant-velocity estimate that drifts by e per second against a constant-velocity ground truth
// (both with the same fixed orientation): every RPE pair over d frames has translation error
// d dt |e| and no rotation error.
DOE_PROPERTY(EvalProperty, RpeOfAConstantVelocityDriftIsAnalytic, 100, ()) {
  const int n = *rc::gen::inRange(8, 120);
  const double dt = *Real(0.01, 0.1, 900);
  const Eigen::Vector3d v = *Vector(1.0), e = *Vector(0.2);
  const Eigen::Matrix3d r0 = *Rotation();
  const int d = *rc::gen::inRange(1, std::max(2, n / 3));
  Trajectory gt, est;
  for (int i = 0; i < n; ++i) {
    Pose g = Pose::Identity(), x = Pose::Identity();
    g.linear() = x.linear() = r0;
    g.translation() = v * (i * dt);
    x.translation() = (v + e) * (i * dt);
    gt.Add(1.3e9 + i * dt, g);
    est.Add(1.3e9 + i * dt, x);
  }
  RpeOptions o;
  o.unit = DeltaUnit::kFrames;
  o.delta = d;
  const RpeResult r = ComputeRpe(gt, est, o);
  const double expected = d * dt * e.norm();
  for (const RpePair& p : r.pairs) {
    // The rotation error is TUM's arccos((trace R - 1) / 2), which turns rounding near the identity
    // into about 1e-6 degrees (tests/core/metrics_test.cc allows 1e-5 for the same reason).
    if (!(std::abs(p.translation - expected) <= 1e-9 * (1 + expected)) || !(p.rotation_deg <= 1e-5))
      FailWith(gt, est, "--delta " + std::to_string(d) + " --delta-unit f",
               "RPE pair (" + std::to_string(p.estimate_i) + ", " + std::to_string(p.estimate_j) + "): translation " +
                   Figures(p.translation, expected) + ", rotation " + Figures(p.rotation_deg, 0) + " deg");
  }
  RC_ASSERT(!r.pairs.empty());
}

// A trajectory written in TUM's format reads back to the same stamps (6 decimals) and poses (9).
DOE_PROPERTY(EvalProperty, TrajectoryFilesReadBackWhatWasWritten, 100, ()) {
  MotionSpec spec = *Motion();
  spec.noise = *Real(0.0, 0.05, 50);
  const Trajectory t = Transformed(MakeTrajectory(spec), *RigidMotion(1000.0));
  const std::string text = FormatTumTrajectory(t, "property test");
  const Trajectory back = ParseTumTrajectory(text, "generated.txt").trajectory;
  RC_ASSERT(back.size() == t.size());
  for (size_t i = 0; i < t.size(); ++i) {
    const double dt = std::abs(back.stamps[i] - t.stamps[i]);
    const double dp = (back.poses[i].translation() - t.poses[i].translation()).norm();
    const double dr = Eigen::AngleAxisd(back.poses[i].linear().transpose() * t.poses[i].linear()).angle();
    if (!(dt <= 5.1e-7) || !(dp <= 1e-8) || !(dr <= 1e-8))
      FailWith(t, back, "", "pose " + std::to_string(i) + " read back " + Figures(dt, 0) + " s, " + Figures(dp, 0) +
                                " m, " + Figures(dr, 0) + " rad off");
  }
}

// associate.py's rules: every pair within the window (strictly), every stamp used at most once, sorted
// by the first list; and no stamp left out that could still have been paired with an unused one.
DOE_PROPERTY(EvalProperty, AssociationIsOneToOneWithinTheWindow, 200, ()) {
  const std::vector<int> a_ms = *rc::gen::container<std::vector<int>>(rc::gen::inRange(0, 3000));
  const std::vector<int> b_ms = *rc::gen::container<std::vector<int>>(rc::gen::inRange(0, 3000));
  std::vector<double> a, b;
  for (int x : a_ms) a.push_back(1.3e9 + x * 1e-3);
  for (int x : b_ms) b.push_back(1.3e9 + x * 1e-3 + 5e-4);  // never equidistant from two a stamps
  std::sort(a.begin(), a.end()), a.erase(std::unique(a.begin(), a.end()), a.end());
  std::sort(b.begin(), b.end()), b.erase(std::unique(b.begin(), b.end()), b.end());
  const double window = *Real(0.001, 0.05, 49);
  const std::vector<Match> m = AssociateStamps(a, b, 0.0, window);
  std::vector<bool> used_a(a.size()), used_b(b.size());
  for (size_t i = 0; i < m.size(); ++i) {
    RC_ASSERT(m[i].first < a.size() && m[i].second < b.size());
    RC_ASSERT(std::abs(a[m[i].first] - b[m[i].second]) < window);
    RC_ASSERT(!used_a[m[i].first] && !used_b[m[i].second]);
    used_a[m[i].first] = used_b[m[i].second] = true;
    if (i > 0) RC_ASSERT(m[i - 1].first < m[i].first);
  }
  // Greedy by smallest difference leaves no unused pair inside the window.
  for (size_t i = 0; i < a.size(); ++i) {
    if (used_a[i]) continue;
    for (size_t j = 0; j < b.size(); ++j) RC_ASSERT(used_b[j] || !(std::abs(a[i] - b[j]) < window));
  }
}

}  // namespace
}  // namespace doe::property
