// The DOE dynamic-feature filter (seed/doe-paper.txt, sections 3.2-3.3, Algorithm 1, Eqs. 1-6) and its
// ablations, behind one interface:
//   none       every keypoint is kept (static);
//   semantic   every keypoint inside a detector box of a dynamic class is removed;
//   geometric  the epipolar test alone: a matched keypoint with D > theta is removed, no boxes;
//   doe        Algorithm 1: inside a box, D > theta -> dynamic, else static ("recovered"); outside every
//              box, the epipolar test alone; unmatched keypoints: inside a box dynamic, outside static;
//   oracle     the ground truth: a keypoint is dynamic where the moving mask is set;
//   doe+       depth and the images: every keypoint tested against the static hypothesis (a pose fitted
//              on what was static, Lucas-Kanade tracks, depth), boxes as depth regions, a neighbour vote
//              (filter/depth_motion.h).
// F is estimated robustly (OpenCV's USAC MAGSAC, seeded) from the matches outside the boxes, falling
// back to all matches when fewer than `min_matches_for_f` lie outside. D is the distance of the
// current keypoint to the epipolar line of its previous match (Eq. 2, pixels); theta is the mean D
// over the N matches (Eq. 6) or a fixed value. Degenerate frames are flagged, never a crash:
// fewer than 8 matches (no geometric test: boxes decide, as `semantic`), a rank-deficient F, and a
// camera that only rotates or does not move (a homography explains the matches: F is undefined, so
// D becomes the homography transfer distance |p2 - H p1|, the same test for a rotation-only motion).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "core/camera.h"
#include "core/detections.h"

namespace doe::filter {

enum class Variant { kNone, kSemantic, kGeometric, kDoe, kOracle, kDoePlus };
// "none", "semantic", "geometric", "doe", "oracle", "doe+"; InputError listing them for another name.
Variant VariantFromName(const std::string& name);
const char* VariantName(Variant variant);

enum class Label : uint8_t { kStatic, kDynamic };

// Why a keypoint got its label.
enum class Reason : uint8_t {
  kKept,              // none: nothing is removed
  kInBox,             // semantic: inside a box
  kOutsideBox,        // semantic: outside every box
  kEpipolar,          // geometric / doe: judged by D against theta (see in_box for which branch)
  kUnmatched,         // no match in the previous frame: dynamic inside a box, static outside
  kNoGeometry,        // degenerate frame (no F): boxes decide
  kGroundTruth,       // oracle
  kMotion3d,          // doe+: the 3-D motion test decided (static; or moving, on the matches alone)
  kRegion,            // doe+: in a box, on the depth layer of its moving evidence
  kBackground,        // doe+: in a box with moving evidence, clearly behind its layer, and still
  kUntested,          // doe+: no match or no reliable depth: dynamic in a box, static outside
  kPropagated,        // doe+: untested, outside the boxes, next to moving keypoints at its depth
  kDrift,             // doe+: outside the boxes, static in this frame's test but drifting over the last frames
  kPersistent,        // doe+: in a box without moving evidence now, on the depth layer of its last evidence
  kDepthDrift,        // doe+: in a box, static in this frame's test but its depth drifting over the last frames
  // doe+'s 3-D motion test found the keypoint moving (kMotion3d is then left for a keypoint the test
  // found static, and for the test on the matches alone), by what one of its hypotheses showed first:
  kFreeSpace,         //   the previous depth there is farther: free space where a static point would have been
  kImageMotion,       //   found in the previous image away from where a static point would have been
  kDepthMotion,       //   found there, but at another depth
  kLongBaseline,      // doe+: static in this frame's test, but at another depth than baseline_frames back
};
const char* ReasonName(Reason reason);

enum class Degeneracy : uint8_t { kNone, kTooFewMatches, kRankDeficientF, kHomography };
inline constexpr size_t kDegeneracyCount = 4;
const char* DegeneracyName(Degeneracy degeneracy);

struct FilterOptions {
  Variant variant = Variant::kDoe;
  std::optional<double> fixed_theta;             // pixels; unset = mean D over the matches (Eq. 6)
  std::vector<std::string> dynamic_classes = {"person"};  // detector classes whose boxes are priors
  double min_confidence = 0.0;                   // detections below it are ignored
  int min_matches_for_f = 20;                    // outside-box matches needed to fit F on them alone
  double ransac_threshold_px = 1.0;              // MAGSAC inlier threshold (pixels)
  double ransac_confidence = 0.999;
  int ransac_iterations = 2000;
  uint64_t seed = 1;                             // RANSAC's random state: runs are deterministic
  double homography_ratio = 0.8;                 // H inliers >= ratio x F inliers: kHomography
  // doe+ (filter/depth_motion.h).
  std::optional<PinholeCamera> camera;           // required: back-projects the depth
  double reprojection_px = 2.5;                  // residual of a moving keypoint at level 0 (x 1.2^level)
  double track_px = 1.6;                         // tracked: distance of a moving keypoint from its prediction
  double depth_base = 0.01, depth_quadratic = 0.003;    // depth residual of a moving keypoint: base + q z^2 (m)
  double surface_base = 0.03, surface_quadratic = 0.01;  // beyond it, another surface: hidden, free space, an edge
  int region_min = 3;                            // moving keypoints a box needs to be a region
  double region_share = 0.15;                    // ... and their share of the box's tested keypoints
  double layer_m = 0.35;                         // half-thickness of a region's depth layer (m)
  double propagate_px = 48, propagate_m = 0.3;   // propagation radius (pixels) and depth window (m)
  double velocity_jump_m = 0.012;                // a change of the camera's translation per frame beyond it is a mover's motion
  // The drift (outside the boxes): each tested keypoint's residual (found - predicted) plus drift_decay
  // times its previous keypoint's drift (kept only where that one's own test found no motion); moving
  // when the sum exceeds drift_px while this frame's residual, at least drift_now_px, points the same
  // way. A surface moving by 0.75-1.6 px per frame (below track_px) is caught within a few frames.
  double drift_decay = 0.7, drift_px = 2.4, drift_now_px = 0.4;
  // The depth drift (inside the boxes): the same sum of each tested keypoint's depth residual (measured
  // - predicted previous depth, metres); moving when it exceeds depth_drift times the one-frame depth
  // tolerance (depth_base + depth_quadratic z^2) while this frame's residual, at least depth_drift_now
  // times it, has the same sign. A person walking at or away from the camera far off changes their
  // depth by less than the tolerance per frame (4 cm at 1.2 m/s, against 5.8 cm at 4 m).
  double depth_drift = 1.2, depth_drift_now = 0.3;
  // The fit leaves out the previously static matches on a box's near layer (its near-quarter depth +
  // layer_m: where a person who sat still stands) while at least fit_outside_min previously static
  // matches lie outside the boxes: a person who starts to move must not take the fit with them.
  int fit_outside_min = 100;
  // The persistence: a box that showed moving evidence and now shows none (a person who stopped, or
  // moves too slowly for one frame) keeps the depth layer of its last evidence while the detector
  // keeps the box (matched frame to frame at an IoU of persist_iou or more), for persist_frames.
  // Only evidence from at least persist_share of the box's tested keypoints is remembered: a body
  // that moved as a whole, not a sitting person's hand.
  int persist_frames = 900;
  double persist_share = 0.5;
  double persist_iou = 0.3;
  int persist_missed = 10;  // frames in a row a remembered box may be missing from the detections
  // The long baseline: a keypoint the test finds static is moved into the frame baseline_frames back
  // (the poses of the frames between composed) and is moving when the depth there is beyond every
  // depth of that pixel's 3x3 by one frame's depth tolerance - farther (it came closer), or nearer
  // by less than layer_m (the same body, gone away; farther off it hid the point). A person 4 m away
  // walking at the camera at 0.7 m/s comes 2.3 cm closer per frame, against a tolerance of 5.8 cm
  // there and a noise of the same order; in 5 frames, 12 cm.
  int baseline_frames = 5;
  // doe+'s parts, each of which can be switched off for an ablation (`doe filter --without`).
  bool plus_tracking = true;                     // every keypoint tracked in the images (else the matches alone)
  bool plus_history = true;                      // the pose fitted on what was static in the previous frame
  bool plus_regions = true;                      // boxes as depth regions (else: untested in a box = dynamic)
  bool plus_vote = true;                         // the neighbours' vote
  bool plus_prior = true;                        // the previous frame's motion competes with the fit (constant velocity)
  bool plus_drift = true;                        // residuals summed along the matches, outside the boxes
  bool plus_persistence = true;                  // a box that moved keeps its moving layer while it is seen
  bool plus_depth_drift = true;                  // depth residuals summed along the matches, inside the boxes
  bool plus_near_layer = true;                   // the fit leaves out the boxes' near layer (fit_outside_min)
  bool plus_depth_edges = true;                  // outside the boxes the depth verdict allows for depth steps within a pixel
  bool plus_baseline = true;                     // the depth against baseline_frames back, for the keypoints the test found static
  void Check() const;                            // throws InputError
};

// doe+: a detector box of this frame and the moving evidence it showed, now or in an earlier frame.
struct BoxMemory {
  cv::Rect2d box;
  float layer = 0;  // median depth (m) of the box's last moving evidence
  int since = 0;    // frames since that evidence (0: this frame)
  int missed = 0;   // frames in a row the detector has not given the box (it is carried on meanwhile)
};

// One frame's input. Keypoints are the current frame's; matches pair current (queryIdx) with previous
// (trainIdx) keypoints, as filter/matcher.h returns them.
struct FilterInput {
  const std::vector<cv::KeyPoint>* current = nullptr;
  const std::vector<cv::KeyPoint>* previous = nullptr;   // may be null for the first frame
  // Where F and D are computed: the keypoints' positions without lens distortion (filter/pipeline.h
  // fills them for a distorted camera); null = the keypoints' own positions. Boxes and masks are
  // always looked up at the keypoints' image positions.
  const std::vector<cv::Point2f>* current_points = nullptr;
  const std::vector<cv::Point2f>* previous_points = nullptr;
  const std::vector<cv::DMatch>* matches = nullptr;      // may be null or empty
  const std::vector<Detection>* detections = nullptr;    // may be null: no boxes
  const cv::Mat* moving_mask = nullptr;                  // CV_8U, oracle only: non-zero = moving
  // doe+: depth (metres, 0 = none) of the current and the previous frame, at the image positions.
  const cv::Mat1f* current_depth = nullptr;
  const cv::Mat1f* previous_depth = nullptr;             // may be null for the first frame
  // doe+, optional: the grey images' pyramids (cv::buildOpticalFlowPyramid, filter/depth_motion.h's
  // LkPyramid) - with both, every keypoint with depth is tracked into the previous image, matched or
  // not - and the previous frame's labels (one per previous keypoint) - with them, the pose is fitted
  // on what was static.
  const std::vector<cv::Mat>* current_pyramid = nullptr;
  const std::vector<cv::Mat>* previous_pyramid = nullptr;
  const std::vector<Label>* previous_labels = nullptr;
  // doe+, optional: the previous frame's FilterReport::motion (current_from_previous), the
  // constant-velocity prior that decides between two rigid motions.
  const cv::Matx44d* previous_motion = nullptr;
  int previous_coasting = 0;                             // the previous report's coasting
  const std::vector<cv::Point2f>* previous_drift = nullptr;  // doe+: the previous report's drift
  const std::vector<float>* previous_depth_drift = nullptr;  // doe+: the previous report's depth drift
  const std::vector<BoxMemory>* previous_boxes = nullptr;  // doe+: the previous report's boxes
  // doe+, optional: the depth of the frame baseline_frames before this one and the camera's motion
  // from it to the previous frame (previous_from_older, metres): the long baseline.
  const cv::Mat1f* older_depth = nullptr;
  cv::Matx44d previous_from_older = cv::Matx44d::eye();
};

struct KeypointDecision {
  Label label = Label::kStatic;
  Reason reason = Reason::kKept;
  bool in_box = false;       // inside a box of a dynamic class
  int previous = -1;         // index of the matched previous keypoint, -1 if unmatched
  double distance = -1.0;    // D (pixels), -1 when unmatched or without geometry
};

struct FilterReport {
  std::vector<KeypointDecision> keypoints;  // one per current keypoint
  cv::Matx33d fundamental = cv::Matx33d::zeros();
  cv::Matx33d homography = cv::Matx33d::zeros();  // set for Degeneracy::kHomography
  bool has_geometry = false;   // F (or H) was estimated and D computed
  bool f_from_all_matches = false;  // too few matches outside the boxes: F fitted on all
  Degeneracy degeneracy = Degeneracy::kNone;
  double theta = 0.0;          // the threshold used (pixels)
  int matches = 0, matches_outside_boxes = 0, inliers = 0;  // inliers of F (doe, geometric) or of the pose (doe+)
  int static_count = 0, dynamic_count = 0;
  // doe+: the relative pose fitted (current_from_previous, metres), when has_geometry.
  cv::Matx44d motion = cv::Matx44d::eye();
  // doe+: per keypoint, the decayed sum of its image residuals (found - predicted, pixels) along its
  // chain of matches: a slowly moving surface adds the same residual frame after frame.
  std::vector<cv::Point2f> drift;
  std::vector<float> depth_drift;
  int coasting = 0;  // doe+: frames in a row (this one included) whose pose is the previous motion, unseen
  std::vector<BoxMemory> boxes;  // doe+: the boxes with moving evidence, now or remembered
};

class DynamicFilter {
 public:
  explicit DynamicFilter(FilterOptions options = {});
  const FilterOptions& options() const { return options_; }
  FilterReport Run(const FilterInput& input) const;

 private:
  FilterOptions options_;
};

// Switches off the doe+ parts named in `list` (comma-separated, from DoePlusPartNames); InputError
// naming an unknown part. DoePlusPartsOff lists those switched off, in that order.
void SwitchOffDoePlusParts(const std::string& list, FilterOptions& options);
std::string DoePlusPartNames();  // "tracking, history, regions, vote, prior, drift, persistence, depth_drift, near_layer, depth_edges, baseline"
std::vector<std::string> DoePlusPartsOff(const FilterOptions& options);

// The boxes of `detections` that count as priors: a dynamic class and at least the minimum confidence.
std::vector<cv::Rect2d> SelectDynamicBoxes(const std::vector<Detection>& detections, const FilterOptions& options);
// Whether p lies in one of the boxes (x in [left, left + width), y likewise): KeypointDecision::in_box.
bool InBox(const cv::Point2f& p, const std::vector<cv::Rect2d>& boxes);

// Shared by the variants' robust fits (doe's F, doe+'s pose).
// The position the geometry works on: `points`' (undistorted) one where given, else the keypoint's.
cv::Point2f GeometryPoint(const std::vector<cv::KeyPoint>& keypoints, const std::vector<cv::Point2f>* points, int index);
// USAC with a uniform sampler, the options' confidence, iterations and seed (deterministic), and
// `threshold_px`; the caller picks the score and the local optimisation.
cv::UsacParams SeededUsac(const FilterOptions& options, double threshold_px);

// D of Eq. 2: distance (pixels) of p2 to the epipolar line F p1.
double EpipolarDistance(const cv::Matx33d& fundamental, const cv::Point2f& p1, const cv::Point2f& p2);

}  // namespace doe::filter
