// Matches the curve features of an object's left and right views on a rectified stereo
// pair and triangulates each match (Byeon 2010 sec. 3.2.3, 3.3). A pair is a candidate
// when it passes every gate of the thesis's four descriptors: the same row (epipolar
// line) within `row_tolerance_px`, a similar column relative to the object's box, a
// similar curve angle, the same or an adjacent scale; and a disparity left.x - right.x
// in [min_disparity_px, max_disparity_px]. Each candidate gets the cost
//   c = (dy / row_tol)^2 + (d_rel / rel_tol)^2 + (d_angle / angle_tol)^2
//       + (d_scale / (max_scale_index_difference + 1))^2,
// each term below 1 inside its gate, and a pair is kept when each is the other's
// cheapest candidate (mutual best; ties go to the lower index). Mutual best is one-to-one
// and drops ambiguous features rather than guess: the object's 3D scale is a maximum
// over point pairs, so one wrong match can set it, while a missed one rarely does.
// The thesis gives no tolerances; ours are in Params with their reasons.
// Immutable after construction: Match() may run on many threads at once.
#pragma once

#include <vector>

#include "silhouette/core/result.h"
#include "silhouette/stereo/stereo_calibration.h"
#include "silhouette/stereo/stereo_types.h"

namespace silhouette {

class StereoMatcher {
 public:
  struct Params {
    // Largest row difference of a match. "Same row" on a rectified pair (sec. 3.2.3);
    // ours: rectification leaves ~0.5 px, and a curve feature sits on a boundary pixel
    // whose position jitters by ~1 px between views. Wider admits more wrong pairs.
    double row_tolerance_px = 2.0;
    // Largest difference of CurveFeature::relative_column. The object's depth makes the
    // two boxes differ (the corners of a turned 0.4 x 0.3 x 0.2 m box at 1.5 m with a
    // 12 cm baseline: up to 0.038); ours leaves room for occlusion or segmentation
    // moving one box's edge by a few percent of its width.
    double relative_column_tolerance = 0.1;
    // Largest curve-angle difference, rad (~17 deg). Ours: the views of a corner from
    // cameras 12 cm apart differ little at 1-2 m, but angles measured on pixel
    // boundaries at the smallest scales jitter by several degrees.
    double angle_tolerance_rad = 0.3;
    // Largest difference of CurveFeature::scale_index: same or adjacent scale, as the
    // two views' boundaries differ in length and the scales are chosen from it.
    int max_scale_index_difference = 1;
    // Disparity range, px (left.x - right.x). Positive: a point in front of the rig.
    // 1 px is ~64 m for fx 535 and 12 cm; 320 px (half a 640 image) is ~0.2 m.
    double min_disparity_px = 1.0;
    double max_disparity_px = 320.0;
    // Fewest features each view must have: the 3D scale needs two points.
    int min_features = 2;

    // OK, or InvalidArgument naming the bad field.
    Status Validate() const;
  };

  // REQUIRES: params.Validate().ok(), else Match() returns its error.
  explicit StereoMatcher(const Params& params) : params_(params) {}

  // The one-to-one matches of `left` and `right` (features of one object in the left
  // and right rectified images), sorted by left index, each with its disparity and 3D
  // point from `calibration`. May be empty when nothing corresponds. Errors:
  // InvalidArgument for invalid Params or calibration, or a feature with a non-finite
  // field ("left[3].point: not finite"); FailedPrecondition when a view has fewer than
  // min_features features, and when the pair looks unrectified: no left/right pair lies
  // within row_tolerance_px of the same row, or none matches on its row while some
  // would match at another row (the message gives their median row offset).
  Result<std::vector<StereoMatch>> Match(const std::vector<CurveFeature>& left,
                                         const std::vector<CurveFeature>& right,
                                         const StereoCalibration& calibration) const;

  const Params& params() const { return params_; }

 private:
  Params params_;
};

}  // namespace silhouette
