// doe+: a dynamic-feature filter that uses what an RGB-D camera gives and the paper's filter does not,
// depth. Only the images' depth, the camera, the matches and the detector's boxes are read - never the
// ground truth.
//
//   1. 3-D motion test. Each matched previous keypoint with a reliable depth (its 3x3 neighbourhood
//      free of a depth discontinuity) is back-projected and moved into the current frame by a relative
//      pose fitted robustly (PnP with USAC, seeded) on the matches outside the boxes - the keypoints
//      most likely static - or on all matches when too few lie outside. A keypoint moves when its
//      reprojection residual exceeds `reprojection_px` (scaled by its pyramid level) or its measured
//      depth differs from the predicted one by more than depth_base + depth_quadratic z^2 (metres;
//      the structured-light noise grows with z^2). Motion along the epipolar lines and towards the
//      camera, invisible to Eq. 2's distance, changes the reprojection or the depth.
//   2. The person as a region. Inside a detector box with moving evidence (at least `region_min`
//      moving keypoints and a share `region_share` of the box's tested keypoints), the depth layer of
//      that evidence (its median depth +- `layer_m`) is dynamic, whatever the test says of single
//      keypoints on it (a body walking at the camera moves slowly in the image); what lies clearly
//      behind it (walls, monitors) is static unless it moved itself. Keypoints without depth in such a
//      box are dynamic. In a box without moving evidence the 3-D test decides, and keypoints it cannot
//      test are dynamic (as doe's unmatched in-box keypoints).
//   3. Propagation. A keypoint the test could not judge (unmatched, or no reliable depth), outside the
//      boxes, is dynamic when at least two moving keypoints lie within `propagate_px` at a depth within
//      `propagate_m` of its own: the untested parts of a mover of no detector class, and hands and feet
//      outside a loose box.
#pragma once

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

}  // namespace doe::filter
