// doe+: a dynamic-feature filter that uses what an RGB-D camera gives and the paper's filter does not,
// depth. Only the images, their depth, the camera, the matches and the detector's boxes are read -
// never the ground truth.
//
//   1. The pose. The relative camera pose is fitted (PnP with USAC, seeded) on the ORB matches whose
//      previous keypoint has a reliable depth (its 3x3 neighbourhood free of a depth edge): on those
//      whose previous keypoint doe+ kept as static (in a box or not), else on those outside the
//      boxes, else on all. The history is what keeps the pose on the background when a mover fills
//      most of the view. With at least fit_outside_min static ones outside the boxes, those on a box's
//      near layer are left out: a person who sat still (static a frame ago) and gets up must not take
//      the fit with them. The fit is then refined on the image tracks (step 2) that agree with it, and
//      so is the previous frame's motion (constant velocity, the prior): the prior wins with more
//      tracks at 0.5 px, or when the fit differs from it by more than `velocity_jump_m` of translation
//      in one frame (a mover's motion: no hand-held or robot camera changes its velocity that fast)
//      while tracks still agree with it. Where none do (a mover fills the view) or no pose can be
//      fitted, the prior itself stands in, for up to 30 frames in a row (FilterReport::coasting).
//   2. The 3-D motion test, for every keypoint with a depth, matched or not. It is back-projected,
//      moved into the previous frame by the pose (the static hypothesis) and looked up there:
//      - the previous depth there is nearer: the point was hidden, no verdict;
//      - it is farther: free space where a static point should have been, it moved;
//      - the same surface: pyramidal Lucas-Kanade, started at the prediction, finds the point in the
//        previous image; it moved when it is found more than `track_px` from the prediction or at
//        another depth (depth_base + depth_quadratic z^2 metres; outside the boxes beyond every
//        depth of the 3x3 where it was found: on a depth step a fraction of a pixel picks the side
//        of the median). The reasons say which:
//        kFreeSpace, kImageMotion, kDepthMotion. The pose is first refined on the
//        tracks that agree with it. A track pulled away by a strong moving edge nearby is caught by
//        Lucas-Kanade on the finest level alone from the prediction: where that finds the patch as well,
//        the point is static; where the window straddles a depth edge, no verdict from the image.
//      On a depth edge (no reliable depth) both sides' depths are tried: static if either explains it.
//      Outside the boxes, a keypoint the test finds static is moving when its drift - its residual
//      plus drift_decay times its previous keypoint's drift, along the ORB matches - exceeds drift_px
//      while this frame's residual points the same way (FilterReport::drift; reason kDrift). Inside
//      the boxes the depth residuals add up the same way (FilterReport::depth_drift; reason
//      kDepthDrift): a person far off walking at or away from the camera changes their depth by less
//      than one frame's tolerance. The long baseline (reason kLongBaseline, everywhere) needs no
//      chain of matches: a keypoint the test finds static is moved into the frame baseline_frames
//      back by the poses in between (each seen, none the prior standing in) and is moving when that
//      frame's 3x3 depths there are all farther by the depth tolerance (it came closer), or all
//      nearer by it but by less than layer_m (the same body, gone away; farther off, it hid the point).
//      Motion along the epipolar lines and towards the camera, invisible to Eq. 2's distance, shows
//      in the track or the depth. Without the image pyramids the matched previous keypoints are
//      moved into the current frame instead (reprojection residual `reprojection_px` x 1.2^level).
//   3. The person as a region. Inside a detector box with moving evidence (at least `region_min`
//      moving keypoints and a share `region_share` of the box's tested keypoints), the untested
//      keypoints on the depth layer of that evidence (its median depth +- `layer_m`, or without depth)
//      are dynamic and those clearly behind it static ("background"). A box without moving evidence
//      that continues one with evidence (the previous frame's box it overlaps most, IoU >= persist_iou;
//      a box the detector misses is carried on for up to persist_missed frames) keeps that evidence's
//      layer: every keypoint on it that its test does not find moving is dynamic ("persistent"), for
//      up to persist_frames - a person who stopped still sways and breathes, below one frame's test.
//      In any other box without moving evidence, untested keypoints of the box's near layer are dynamic.
//   4. Propagation. An untested keypoint outside the boxes is dynamic when at least two moving
//      keypoints lie within `propagate_px` at a depth within `propagate_m` of its own; a tested one
//      flips with a clear majority of its neighbours (an isolated residual among still ones is noise).
#pragma once

#include <deque>
#include <vector>

#include <opencv2/core.hpp>

#include "filter/dynamic_filter.h"

namespace doe::filter {

// Labels every keypoint of `report` (in_box and previous already set) for doe+; fills distance with
// the reprojection residual (pixels) where the 3-D test ran, has_geometry when the pose was fitted.
void RunDepthMotion(const FilterInput& input, const FilterOptions& options, FilterReport& report);

// The depth (metres) at pixel p: the median of the valid depths in its 3x3 neighbourhood, or 0 when
// fewer than 5 are valid or they span more than 0.05 m + 5 % (a depth discontinuity: the keypoint may
// sit on either side of an occluding edge).
float ReliableDepth(const cv::Mat1f& depth, const cv::Point2f& p);

// The nearest and farthest valid depth (metres) within `radius` pixels of p (0 and 0 without one).
void DepthRange(const cv::Mat1f& depth, const cv::Point2f& p, float* nearest, float* farthest, int radius = 1);

// The Lucas-Kanade pyramid of a colour (BGR) or grey image that RunDepthMotion tracks on
// (FilterInput::current_pyramid / previous_pyramid).
std::vector<cv::Mat> LkPyramid(const cv::Mat& image);

// What doe+ carries from one frame to the next: the depth, the image pyramid, the labels, the motion,
// the drift and the remembered boxes; and for the long baseline the last baseline_frames depths and
// motions.
class DepthMotionHistory {
 public:
  // Keeps the last frames for the long baseline when options.plus_baseline.
  explicit DepthMotionHistory(const FilterOptions& options = {})
      : baseline_frames_(options.plus_baseline ? options.baseline_frames : 0) {}
  // Fills input's doe+ fields for a frame (colour BGR or grey, depth in metres); the previous
  // frame's when `has_previous` and one was kept. `input` points into this object and `depth`
  // until Keep.
  void Prepare(const cv::Mat& image, const cv::Mat1f& depth, bool has_previous, FilterInput& input);
  // Keeps the prepared frame (and its labels in `report`) as the previous one.
  void Keep(const FilterReport& report);

 private:
  cv::Mat1f depth_;
  cv::Mat grey_;
  std::vector<cv::Mat> pyramid_, previous_pyramid_;
  std::vector<Label> previous_labels_;
  std::vector<cv::Point2f> previous_drift_;
  std::vector<float> previous_depth_drift_;
  std::vector<BoxMemory> previous_boxes_;
  // The last frames' depths and motions (current_from_previous; has_motion false where the frame had
  // no seen pose, which breaks the chain), newest first: the previous frame's, and for the long
  // baseline baseline_frames of them.
  struct Older {
    cv::Mat1f depth;
    cv::Matx44d motion;
    bool has_motion = false;
  };
  std::deque<Older> older_;
  int baseline_frames_ = 0;  // 0: no long baseline
  cv::Matx44d previous_motion_ = cv::Matx44d::eye();
  bool has_previous_motion_ = false;
  int previous_coasting_ = 0;
};

}  // namespace doe::filter
