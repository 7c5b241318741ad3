#include "slam/bundle_adjuster.h"

#include <cmath>

#include <ceres/ceres.h>
#include <ceres/rotation.h>

namespace doe::slam {

namespace {

// Pose block: a unit quaternion (x, y, z, w, Eigen's storage order) and a translation, camera_from_world.
struct ReprojectionCost {
  ReprojectionCost(const PinholeCamera& camera, double baseline_fx, const BaObservation& o)
      : fx(camera.fx), fy(camera.fy), cx(camera.cx), cy(camera.cy), bf(baseline_fx), u(o.pixel.x()), v(o.pixel.y()),
        ur(o.right_u), inv_sigma(1.0 / o.sigma) {}

  template <typename T>
  bool operator()(const T* q, const T* t, const T* x, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rotation(q);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> translation(t);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> point(x);
    const Eigen::Matrix<T, 3, 1> p = rotation * point + translation;
    if (p.z() <= T(1e-6)) {
      residual[0] = residual[1] = residual[2] = T(0);
      return true;
    }
    const T pu = T(fx) * p.x() / p.z() + T(cx);
    const T pv = T(fy) * p.y() / p.z() + T(cy);
    residual[0] = (T(u) - pu) * T(inv_sigma);
    residual[1] = (T(v) - pv) * T(inv_sigma);
    residual[2] = ur >= 0 ? (T(ur) - (pu - T(bf) / p.z())) * T(inv_sigma) : T(0);
    return true;
  }

  double fx, fy, cx, cy, bf, u, v, ur, inv_sigma;
};

Eigen::Vector3d Residual(const PinholeCamera& camera, double bf, const Pose& camera_from_world,
                         const Eigen::Vector3d& point, const BaObservation& o) {
  const Eigen::Vector3d p = camera_from_world * point;
  if (p.z() <= 1e-6) return Eigen::Vector3d::Constant(1e3);
  const double u = camera.fx * p.x() / p.z() + camera.cx, v = camera.fy * p.y() / p.z() + camera.cy;
  return {o.pixel.x() - u, o.pixel.y() - v, o.right_u >= 0 ? o.right_u - (u - bf / p.z()) : 0.0};
}

}  // namespace

double ReprojectionRms(const PinholeCamera& camera, double bf, const BaProblem& problem) {
  if (problem.observations.empty()) return 0;
  double sum = 0;
  int terms = 0;
  for (const BaObservation& o : problem.observations) {
    const Eigen::Vector3d r = Residual(camera, bf, problem.camera_from_world[o.camera], problem.points[o.point], o);
    sum += r.head<2>().squaredNorm() + (o.right_u >= 0 ? r.z() * r.z() : 0.0);
    terms += o.right_u >= 0 ? 3 : 2;
  }
  return std::sqrt(sum / terms);
}

BaReport BundleAdjust(const PinholeCamera& camera, double bf, BaProblem* problem, const BaOptions& options) {
  BaReport report;
  if (problem->observations.empty()) return report;
  report.initial_rms_px = ReprojectionRms(camera, bf, *problem);
  const size_t cameras = problem->camera_from_world.size();
  std::vector<Eigen::Vector4d> quaternions(cameras);
  std::vector<Eigen::Vector3d> translations(cameras);
  for (size_t c = 0; c < cameras; ++c) {
    const Eigen::Quaterniond q(problem->camera_from_world[c].rotation());
    quaternions[c] = q.normalized().coeffs();
    translations[c] = problem->camera_from_world[c].translation();
  }
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem ceres_problem(problem_options);
  ceres::EigenQuaternionManifold quaternion_manifold;
  ceres::HuberLoss huber_rgbd(options.huber_rgbd), huber_mono(options.huber_mono);
  std::vector<bool> used(cameras, false);
  for (const BaObservation& o : problem->observations) {
    auto* cost = new ceres::AutoDiffCostFunction<ReprojectionCost, 3, 4, 3, 3>(new ReprojectionCost(camera, bf, o));
    ceres_problem.AddResidualBlock(cost, o.right_u >= 0 ? &huber_rgbd : &huber_mono, quaternions[o.camera].data(),
                                   translations[o.camera].data(), problem->points[o.point].data());
    used[o.camera] = true;
  }
  for (size_t c = 0; c < cameras; ++c) {
    if (!used[c]) continue;
    ceres_problem.SetManifold(quaternions[c].data(), &quaternion_manifold);
    if (problem->fixed[c]) {
      ceres_problem.SetParameterBlockConstant(quaternions[c].data());
      ceres_problem.SetParameterBlockConstant(translations[c].data());
    }
  }
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::SPARSE_SCHUR;
  if (!ceres::IsSparseLinearAlgebraLibraryTypeAvailable(solver.sparse_linear_algebra_library_type))
    solver.linear_solver_type = ceres::DENSE_SCHUR;
  solver.max_num_iterations = options.iterations;
  solver.num_threads = 1;
  solver.minimizer_progress_to_stdout = false;
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &ceres_problem, &summary);
  report.iterations = static_cast<int>(summary.iterations.size());
  report.converged = summary.termination_type == ceres::CONVERGENCE;
  for (size_t c = 0; c < cameras; ++c) {
    if (!used[c] || problem->fixed[c]) continue;
    Pose pose = Pose::Identity();
    pose.linear() = Eigen::Quaterniond(quaternions[c]).normalized().toRotationMatrix();
    pose.translation() = translations[c];
    problem->camera_from_world[c] = pose;
  }
  report.final_rms_px = ReprojectionRms(camera, bf, *problem);
  report.outlier.resize(problem->observations.size());
  for (size_t i = 0; i < problem->observations.size(); ++i) {
    const BaObservation& o = problem->observations[i];
    const Eigen::Vector3d r = Residual(camera, bf, problem->camera_from_world[o.camera], problem->points[o.point], o);
    const double chi2 = r.squaredNorm() / (o.sigma * o.sigma);
    report.outlier[i] = chi2 > (o.right_u >= 0 ? options.chi2_rgbd : options.chi2_mono);
  }
  return report;
}

}  // namespace doe::slam
