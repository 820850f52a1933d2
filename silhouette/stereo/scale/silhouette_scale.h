// The 3D scale of an object from its two segmented silhouettes (ours; the
// thesis's D of sec. 3.3 measured on the whole outline instead of its curve features).
// On a rectified pair a silhouette's leftmost and rightmost pixel on one row are the
// same two occluding-contour points in both views, so every row the object spans in
// both masks gives two correspondences without any feature matching: the left edges'
// disparity and the right edges'. Each edge's disparities are median-filtered along
// the rows (one row's segmentation noise does not set a point), edges whose depth is
// far from the object's median are dropped (an occluder's edge, a stray region), the
// rest are triangulated, and the scale is their largest pairwise distance, as eq. 3.5.
// Why: D over a handful of matched curve features moves whenever one feature is missed,
// found in one view only or matched wrongly (a smooth bottle has almost none); the
// silhouette has hundreds of rows, and a maximum over its extremes is what the thesis's
// D approximates. The 3D points keep the depth, so a yawed object keeps its width.
// On a rectified pair the two silhouettes' row profiles (pixels per row) line up; the
// profile shift that fits best is measured first, so an unrectified pair is refused
// from its silhouettes, not from a handful of features.
// Immutable after construction: Measure() may run on many threads at once.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "silhouette/core/result.h"
#include "silhouette/stereo/stereo_calibration.h"

namespace silhouette {

struct SilhouetteScaleMeasurement {
  double scale_m = 0;             // the largest distance between two edge points, m
  Eigen::Vector3d first, second;  // the two points spanning it (left camera frame)
  int rows = 0;                   // rows the object spans in both masks
  int edges_used = 0;             // edge points triangulated (after outlier removal)
  double median_depth_m = 0;      // of all edge points before outlier removal
  int row_offset_px = 0;          // right profile's best shift against the left's
};

// Whether `status` is Measure()'s refusal of silhouettes that line up only at a row
// shift ("unrectified"), as the stages above it receive it (prefixed or not).
bool IsUnrectifiedRefusal(const Status& status);

class SilhouetteScale {
 public:
  struct Params {
    // Rows used at most, evenly spread over the object's rows: the largest distance is
    // quadratic in the points (2 per row). 240 rows keep it under ~0.3 ms while an
    // object of 480 rows loses at most one row of height (~0.2 %).
    int max_rows = 240;
    // Window (rows, odd) of the median filter along each edge's disparities. Ours: 5
    // removes single-row spikes of a 1-2 px boundary jitter and keeps a step (a chair's
    // back behind its seat) that lasts 3 rows or more.
    int median_rows = 5;
    // Disparity range of a row edge, px, as StereoMatcher::Params.
    double min_disparity_px = 1.0;
    double max_disparity_px = 320.0;
    // Edge points farther in depth than this from the median of all of them are
    // dropped, m (0: none). As StereoMeasurer's choice for the curve features: 0.75 m
    // keeps the depth extent of the largest objects seen obliquely.
    double max_depth_from_median_m = 0.75;
    // Fewest rows in both masks for a scale: an object a few rows tall is a speck.
    int min_rows = 4;
    // Row shifts of the right silhouette tried (+-), px, and the largest accepted. Ours:
    // rectification leaves ~0.5 px and a segmented edge jitters by ~1 px, so 2 px is
    // still rectified; a pair off by more is refused (its disparities would be wrong).
    int row_offset_search_px = 24;
    int max_row_offset_px = 2;

    // OK, or InvalidArgument naming the bad field.
    Status Validate() const;
  };

  explicit SilhouetteScale(const Params& params) : params_(params) {}

  // The scale of the object of `left_mask` / `right_mask` (CV_8UC1, nonzero on the
  // object, the same size, rectified views). InvalidArgument for bad Params, masks or
  // calibration; FailedPrecondition when the silhouettes line up best at a row shift
  // beyond max_row_offset_px (the message says "unrectified" and gives the shift), or
  // when fewer than min_rows rows hold the object in both masks with a disparity in
  // range (the views show different things). `known_rectified`: the caller has found
  // the pair rectified from the whole scene, so a shifted profile is the masks'
  // disagreement (an occluder that hides more of the object in one view, a region
  // found in one view only), not the pair's: the shift is reported, not refused, and
  // the rows are taken as they are.
  Result<SilhouetteScaleMeasurement> Measure(const cv::Mat& left_mask, const cv::Mat& right_mask,
                                             const StereoCalibration& calibration,
                                             bool known_rectified = false) const;

  const Params& params() const { return params_; }

 private:
  Params params_;
};

}  // namespace silhouette
