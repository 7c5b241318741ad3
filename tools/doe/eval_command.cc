// doe eval GT EST: trajectory error (ATE and RPE) as the TUM RGB-D benchmark tools compute it.
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "core/metrics.h"
#include "core/metrics_json.h"
#include "core/trajectory.h"
#include "tools/doe/command.h"

namespace doe::cli {

namespace {

struct EvalFlags {
  std::string ground_truth, estimate;
  double delta = 1.0;
  Alignment alignment = Alignment::kSe3;
  std::optional<double> max_difference;  // unset: the convention's (0.02 s tum, 0.01 s evo)
  std::optional<DeltaUnit> delta_unit_given;
  Convention convention = Convention::kTum;
  double offset = 0.0;
  bool json = false;
};

void PrintStatsRow(const char* label, const ErrorStats& s) {
  std::printf("  %-10s %10.6f %10.6f %10.6f %10.6f %10.6f %10.6f\n", label, s.rmse, s.mean, s.median,
              s.std, s.min, s.max);
}

int RunEval(const EvalFlags& flags) {
  const bool evo = flags.convention == Convention::kEvo;
  // The conventions' defaults: TUM's RPE per second and 0.02 s window; evo's 1 frame and 0.01 s.
  const DeltaUnit delta_unit = flags.delta_unit_given.value_or(evo ? DeltaUnit::kFrames : DeltaUnit::kSeconds);
  const double max_difference = flags.max_difference.value_or(evo ? kEvoMaxDifference : kTumMaxDifference);
  TrajectoryFile gt = ReadTumTrajectory(flags.ground_truth);
  TrajectoryFile est = ReadTumTrajectory(flags.estimate);
  for (const auto* file : {&gt, &est})
    for (const std::string& w : file->warnings) std::fprintf(stderr, "doe: warning: %s\n", w.c_str());

  AteOptions ate_options;
  ate_options.convention = flags.convention;
  ate_options.alignment = flags.alignment;
  ate_options.max_difference = max_difference;
  ate_options.offset = flags.offset;
  RpeOptions rpe_options;
  rpe_options.convention = flags.convention;
  rpe_options.delta = flags.delta;
  rpe_options.unit = delta_unit;
  rpe_options.max_difference = max_difference;
  rpe_options.offset = flags.offset;
  rpe_options.Check();  // flag errors before any work

  const AteResult ate = ComputeAte(gt.trajectory, est.trajectory, ate_options);
  const RpeResult rpe = ComputeRpe(gt.trajectory, est.trajectory, rpe_options);
  const char* unit = delta_unit == DeltaUnit::kSeconds ? "s" : "f";

  if (flags.json) {
    const Eigen::Matrix3d r = ate.gt_from_estimate.linear();
    const Eigen::Vector3d t = ate.gt_from_estimate.translation();
    nlohmann::json out = {
        {"ground_truth", {{"path", flags.ground_truth}, {"poses", gt.trajectory.size()}}},
        {"estimate", {{"path", flags.estimate}, {"poses", est.trajectory.size()}}},
        {"pairs", ate.matches.size()},
        {"convention", ConventionName(flags.convention)},
        {"max_difference", max_difference},
        {"offset", flags.offset},
        {"align", AlignmentName(flags.alignment)},
        {"alignment",
         {{"rotation", {{r(0, 0), r(0, 1), r(0, 2)}, {r(1, 0), r(1, 1), r(1, 2)}, {r(2, 0), r(2, 1), r(2, 2)}}},
          {"translation", {t.x(), t.y(), t.z()}},
          {"scale", ate.scale}}},
        {"ate", ErrorStatsJson(ate.stats)},
        {"rpe",
         {{"delta", flags.delta},
          {"delta_unit", unit},
          {"pairs", rpe.pairs.size()},
          {"trans_rmse", rpe.translation.rmse},
          {"trans_mean", rpe.translation.mean},
          {"trans_median", rpe.translation.median},
          {"trans_std", rpe.translation.std},
          {"trans_min", rpe.translation.min},
          {"trans_max", rpe.translation.max},
          {"rot_rmse_deg", rpe.rotation_deg.rmse},
          {"rot_mean_deg", rpe.rotation_deg.mean},
          {"rot_median_deg", rpe.rotation_deg.median},
          {"rot_std_deg", rpe.rotation_deg.std},
          {"rot_min_deg", rpe.rotation_deg.min},
          {"rot_max_deg", rpe.rotation_deg.max}}},
    };
    std::cout << out.dump(2) << "\n";
    return 0;
  }

  std::printf("ground truth  %s (%zu poses)\n", flags.ground_truth.c_str(), gt.trajectory.size());
  std::printf("estimate      %s (%zu poses)\n\n", flags.estimate.c_str(), est.trajectory.size());
  if (evo) std::printf("evo's definitions (evo_ape -a, evo_rpe: consecutive pairs)\n");
  std::printf("ATE  %zu pose pairs (max difference %.3f s, offset %.3f s), %s alignment", ate.matches.size(),
              max_difference, flags.offset, AlignmentName(flags.alignment));
  if (flags.alignment == Alignment::kSim3) std::printf(", scale %.6f", ate.scale);
  std::printf("\n  %-10s %10s %10s %10s %10s %10s %10s\n", "", "rmse", "mean", "median", "std", "min", "max");
  PrintStatsRow("trans (m)", ate.stats);
  std::printf("\nRPE  %zu pose pairs, delta %g %s\n", rpe.pairs.size(), flags.delta,
              delta_unit == DeltaUnit::kSeconds ? "s" : "frames");
  std::printf("  %-10s %10s %10s %10s %10s %10s %10s\n", "", "rmse", "mean", "median", "std", "min", "max");
  PrintStatsRow("trans (m)", rpe.translation);
  PrintStatsRow("rot (deg)", rpe.rotation_deg);
  return 0;
}

}  // namespace

Command AddEvalCommand(CLI::App& root) {
  auto flags = std::make_shared<EvalFlags>();
  CLI::App* app = root.add_subcommand(
      "eval",
      "Trajectory error of EST against GT, as the TUM RGB-D benchmark tools compute it.\n"
      "ATE: associate stamps (max difference 0.02 s), align EST onto GT (Horn, SE(3)), translational\n"
      "error statistics (evaluate_ate.py). RPE: fixed delta, no alignment, every pair used\n"
      "(evaluate_rpe.py --fixed_delta --max_pairs 0). Files: 'timestamp tx ty tz qx qy qz qw' lines.");
  app->add_option("GT", flags->ground_truth, "ground-truth trajectory (TUM format)")->required();
  app->add_option("EST", flags->estimate, "estimated trajectory (TUM format)")->required();
  app->add_option("--delta", flags->delta, "RPE delta, in --delta-unit (default 1)")
      ->check(CLI::PositiveNumber);
  const std::map<std::string, DeltaUnit> units = {{"s", DeltaUnit::kSeconds}, {"f", DeltaUnit::kFrames}};
  app->add_option("--delta-unit", flags->delta_unit_given,
                  "RPE delta unit: s (seconds, the default) or f (frames, the default with --convention evo)")
      ->transform(CLI::CheckedTransformer(units, CLI::ignore_case));
  const std::map<std::string, Alignment> aligns = {
      {"se3", Alignment::kSe3}, {"sim3", Alignment::kSim3}, {"none", Alignment::kNone}};
  app->add_option("--align", flags->alignment,
                  "ATE alignment: se3 (Horn, the TUM tool; default), sim3 (with scale, as evo -as), none")
      ->transform(CLI::CheckedTransformer(aligns, CLI::ignore_case));
  app->add_option("--max-difference", flags->max_difference,
                  "association window in seconds (default 0.02, strict <; with --convention evo 0.01, <=)")
      ->check(CLI::PositiveNumber);
  const std::map<std::string, Convention> conventions = {{"tum", Convention::kTum}, {"evo", Convention::kEvo}};
  app->add_option("--convention", flags->convention,
                  "tum (the TUM benchmark tools, default) or evo (evo_ape -a / evo_rpe: evo's association and\n"
                  "its consecutive RPE pairs, delta in frames)")
      ->transform(CLI::CheckedTransformer(conventions, CLI::ignore_case));
  app->add_option("--offset", flags->offset, "seconds added to EST's stamps (default 0)");
  app->add_flag("--json", flags->json, "print one JSON object to stdout instead of a table");
  return {app, [flags] { return RunEval(*flags); }};
}

}  // namespace doe::cli
