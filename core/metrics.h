// Trajectory error exactly as the TUM RGB-D benchmark tools define it.
//  ATE (evaluate_ate.py): associate stamps (associate.py), align the estimated positions onto the
//   ground truth in closed form (Horn/Umeyama: SE(3) by default, Sim(3) or none on request), then
//   statistics of the per-pair translational error.
//  RPE (evaluate_rpe.py --fixed_delta): for each estimated pose i, j = the pose closest to i + delta
//   (frames or seconds), skipped when j is the last pose; ground-truth poses are the closest stamps,
//   rejected if farther than 2 x the median ground-truth interval; error =
//   ominus(ominus(E_j, E_i), ominus(G_j, G_i)). All pairs are used (the tool's --max_pairs 0),
//   so no random subsampling.
// With Convention::kEvo both follow evo (evo_ape -a / evo_rpe, github.com/MichaelGrupp/evo) instead:
//  its association (AssociateStampsEvo, default window 0.01 s), the same closed-form alignment, and for
//  the RPE the consecutive pairs (0, d), (d, 2d), ... of the associated poses, d in frames (evo's
//  default, not all pairs), every one kept; the error (G_i^-1 G_j)^-1 (E_i^-1 E_j), whose translation
//  differs from TUM's (E_j^-1 E_i)^-1 (G_j^-1 G_i) once the camera turns (the rotation angle does not).
#pragma once

#include <string>
#include <vector>

#include "core/association.h"
#include "core/trajectory.h"

namespace doe {

// The q-quantile (q in [0, 1]) of `values` by linear interpolation between closest ranks, as numpy's
// default percentile: with the values sorted x[0] <= ... <= x[n-1] and h = q (n - 1), it is
// (1 - f) x[floor h] + f x[floor h + 1], f = h - floor h. q = 0.5 is the median (the mean of the two
// middle values of an even count), q = 1 the maximum. `values` must be non-empty.
double Percentile(std::vector<double> values, double q);

// Statistics as numpy computes them: rmse = sqrt(mean(e^2)), std with ddof = 0, median averaging the
// two middle values of an even count (Percentile 0.5).
struct ErrorStats {
  size_t count = 0;
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0;
  static ErrorStats Of(std::vector<double> values);  // values must be non-empty
};

enum class Alignment { kSe3, kSim3, kNone };
const char* AlignmentName(Alignment alignment);

// Whose definitions: the TUM benchmark tools' (the default) or evo's.
enum class Convention { kTum, kEvo };
const char* ConventionName(Convention convention);

struct AteOptions {
  Convention convention = Convention::kTum;
  Alignment alignment = Alignment::kSe3;  // se3 = the TUM tool; sim3 = evo -as; none
  double max_difference = kTumMaxDifference;  // seconds, association window (strict < for tum, <= for evo)
  double offset = 0.0;                        // seconds added to the estimate's stamps
  void Check() const;                         // throws InputError
};

struct AteResult {
  std::vector<Match> matches;      // first = ground-truth index, second = estimate index
  Pose gt_from_estimate;           // the alignment applied to the estimate (rotation, translation)
  double scale = 1.0;              // Sim(3) scale (1 for se3 and none)
  std::vector<double> errors;      // metres, one per match
  ErrorStats stats;
};

// Throws InputError if no stamps associate, or too few pairs for the alignment (3 for se3/sim3).
AteResult ComputeAte(const Trajectory& ground_truth, const Trajectory& estimate,
                     const AteOptions& options = {});

enum class DeltaUnit { kSeconds, kFrames };

struct RpeOptions {
  Convention convention = Convention::kTum;
  double delta = 1.0;                   // > 0; a whole number of frames for kFrames
  DeltaUnit unit = DeltaUnit::kSeconds;  // papers quote RPE per 1 s; evo: frames only
  double max_difference = kEvoMaxDifference;  // seconds, evo's association window (unused for tum)
  double offset = 0.0;                  // seconds added to the estimate's stamps
  void Check() const;                   // throws InputError
};

struct RpePair {
  size_t estimate_i = 0, estimate_j = 0;  // indices into the estimate
  size_t gt_i = 0, gt_j = 0;              // indices into the ground truth
  double translation = 0;                 // metres
  double rotation_deg = 0;                // degrees
};

struct RpeResult {
  std::vector<RpePair> pairs;
  ErrorStats translation;   // metres
  ErrorStats rotation_deg;  // degrees
};

// Throws InputError (with the tool's reasons) if fewer than 2 stamps overlap or fewer than 2 pairs
// survive.
RpeResult ComputeRpe(const Trajectory& ground_truth, const Trajectory& estimate,
                     const RpeOptions& options = {});

}  // namespace doe
