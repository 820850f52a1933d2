// Multi-scale curve features on an object's boundary (Byeon 2010, sec. 3.2; ../shared/REFERENCE.md
// D.2): the high-curvature points the stereo matcher pairs between the left and right
// views and triangulates for the object's 3D scale.
//   0. The boundary pixels are smoothed along the boundary (Gaussian, sigma 1 point) and
//      resampled at steps of 1 px of arc (ours, not the thesis's: on raw 8-connected
//      pixels a diagonal step is sqrt 2 px and an axis step 1 px, so a scale of n
//      points spans up to 41 % more arc, and a cost up to 41 % more, on one side of a
//      rotated shape than on another, and the staircase alone gives costs of ~1 / n;
//      both break the rotation invariance the thesis relies on). The thesis's raw form
//      is kept selectable (smoothing_sigma_points = 0, resample_by_arc_length = false).
//   1. Five scales n_1 < ... < n_5 from the boundary length (sec. 3.2.2: "the length of
//      vectors n_j depend on the number of maximum boundary points"; the thesis gives no
//      formula, ours is below): the largest a fixed fraction of the length, the others a
//      fixed ratio apart, so the scales follow the object's size in the image.
//   2. Curvature cost per sample and scale, eq. (3.3)-(3.4):
//      r_ij = || p(i - n_j) - 2 p_i + p(i + n_j) ||, normR_ij = r_ij / n_j (indices cyclic).
//      At a corner of angle a between straight arms normR = 2 cos(a / 2) at any scale
//      shorter than the arms (a dimensionless cost, hence one threshold for all scales);
//      on a circle of N samples normR ~ 2 pi n / N.
//   3. A sample is selected at scale j when normR_ij is a maximum among the samples within
//      +-window(n_j) along the boundary at that scale and >= normR of the same sample at
//      the adjacent scales (Fig. 3.6), and normR_ij >= min_cost (drops straight-edge
//      noise and circles).
//   4. Selected samples form curve areas: two selected samples (at scales a, b) belong to
//      the same area when they lie within (n_a + n_b) / 2 samples of each other along the
//      boundary, i.e. their operators' half-supports overlap; areas chain. Each area
//      keeps its highest-cost sample ("the largest difference curve", sec. 3.2.2), the
//      larger scale on an exact tie.
//   5. Each kept sample's curve angle (Fig. 3.7) between p(i - n) - p_i and p(i + n) - p_i
//      at its scale, in [0, pi], on the smoothed samples (a corner's sample lies
//      ~0.5-1 px inside the corner: angles read up to ~atan(1 / n) wide, alike in both
//      views), and whether the corner is concave; its position is the input pixel near
//      the sample farthest from the midpoint of p(i - n) and p(i + n), the corner's tip.
// Invariance: translation exactly (up to rounding); rotation and uniform scale
// approximately, the scales being fractions of the arc length. Over rotations every 3 deg
// and scales 0.5-2x of a square, a triangle (50, 60, 70 deg) and an L drawn with fillPoly
// (1800 boundaries): the count always right, positions <= 1 px off, angles <= 0.13 rad,
// the square's cost 1.31-1.40. The thesis's raw form on the same: counts right, positions
// <= 2.2 px, angles <= 0.20 rad, the square's cost 1.41-2.00, and circles of radius
// 10-70 px show 4-12 features (none from 25 px here).
// Known limit (the method's): an ideal corner has nearly the same normR at every scale
// that fits on its arms; the smoothing lowers it at the small scales, so a corner
// usually reports the largest scale that fits, but where costs are this close pixel
// noise can decide: matchers should allow +-1 scale index. Blunt corners (over ~150 deg
// at the default min_cost) and features closer than ~n_5 along the boundary are missed;
// a broad maximum (the end of an ellipse) is placed within a few px of its centre.
// Cost: ~60 us on one core for a 1384-point boundary of a 640 x 480 object
// (bench/stereo_curves_bench.cc).
// Immutable after construction: Detect() may run on many threads at once.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "silhouette/core/result.h"
#include "silhouette/stereo/stereo_types.h"

namespace silhouette {

class CurveFeatureDetector {
 public:
  static constexpr int kScales = 5;  // sec. 3.2.2: "we considered five scale spaces"

  struct Params {
    // n_5 = round(largest_scale_fraction * boundary samples (its arc length in px)). The thesis
    // picks "the highest n_j depending on the object size" without a number; 5 % keeps the top
    // scale's arms (+-5 %) inside the sides of the objects it names (a side of a
    // box-like object is >= ~12 % of its outline) and leaves a circle's cost at it
    // (~2 pi * fraction = 0.31) under min_cost. Larger finds rounder corners but merges
    // corners closer than n_5 and lets circles through.
    double largest_scale_fraction = 0.05;
    // n_(j-1) = n_j / scale_ratio (before rounding): n_1 = n_5 / 4 at the default,
    // an octave per two scales as in SIFT-like scale spaces. The thesis is silent.
    double scale_ratio = 1.41421356237;
    // No scale below this many samples: at small n what is left of the pixel
    // staircase, and any ragged pixel of a segmented mask, reaches min_cost (with 15 %
    // of a 60 px square's edge pixels flipped, 3 gave extra features in 20 of 20
    // trials, 4 in 11, 5 in 2). Boundaries under ~400 samples then get scales 5, 6, ...
    // below n_5 (no longer proportional to their length), and circles under ~25 px
    // radius show the digitisation's 4 corners.
    int min_scale_samples = 5;
    // Half-width of the along-boundary maximum test, as a fraction of the scale: a
    // point must be the largest within +-round(window_fraction * n_j). At 1 the window
    // is the operator's own reach, so one maximum per 2 n_j points at most.
    double window_fraction = 1.0;
    // Gaussian smoothing of the pixels along the boundary before the cost, in boundary
    // points (0: none, the thesis's raw pixels). 1 flattens the 8-connected staircase
    // (which alone gives normR up to ~1 / n) and moves a corner's pixel by < 0.5 px;
    // more rounds corners and costs them at the small scales.
    double smoothing_sigma_points = 1.0;
    // Resample at equal steps (~1 px) of arc length, so that a scale spans the same arc
    // on every side of a rotated shape (false: the thesis's boundary points).
    bool resample_by_arc_length = true;
    // Lowest normR a feature may have (sec. 3.2.2 gives none; ours). At a corner
    // normR = 2 cos(angle / 2) (axis-aligned arms), so 0.5 keeps corners up to ~151 deg
    // while straight edges (~0 after smoothing) and circles (~0.31 at the top scale)
    // stay below. Raising it drops blunter corners.
    double min_cost = 0.5;
    // Shorter boundaries are refused: five distinct scales of >= min_scale_samples
    // need room, and an object of a few pixels has no stable corners.
    int min_boundary_points = 20;

    // OK, or InvalidArgument naming the bad field ("curve_features.min_cost: ...").
    Status Validate() const;
  };

  explicit CurveFeatureDetector(const Params& params) : params_(params) {}

  // The five scales (samples, strictly increasing) for a boundary of `samples` samples
  // (its arc length in px with resample_by_arc_length, else its points).
  // InvalidArgument for invalid Params, or when n_5 would reach half the boundary
  // (p(i - n) and p(i + n) would meet).
  Result<std::array<int, kScales>> Scales(int samples) const;

  // The curve features of `boundary`, ordered by boundary_index. `boundary` is a closed
  // outline in order, 8-connected, one point per boundary pixel (cv::findContours with
  // CHAIN_APPROX_NONE), either orientation, any start point. relative_column is taken
  // within the boundary's own bounding box (the object's box when the boundary is its
  // outer contour): (x - left) / (right - left), 0.5 for a one-column box.
  // InvalidArgument for invalid Params, an empty boundary or one of fewer than
  // min_boundary_points points or too short an arc for the five scales (a sliver, all
  // points equal), or two consecutive points (the last and the first included) that
  // are not 8-neighbours.
  // An OK result may be empty (a circle, a blob without corners).
  Result<std::vector<CurveFeature>> Detect(const std::vector<cv::Point>& boundary) const;

  const Params& params() const { return params_; }

 private:
  Params params_;
};

}  // namespace silhouette
