// Training outlines of a positive contour that a few scans do not show: the object
// mirrored left to right (a person facing the other way, a chair seen from its other
// side) and cut away from below or above, as furniture and the field of view cut
// objects (Stiene 2006 Fig. 9 measures how recognition falls as a person is cut; the
// paper trains on whole persons only). Derived from the stored contour at each
// training, never stored, so changing the params and retraining recomputes them.
// Pure functions: thread-safe.
#pragma once

#include <vector>

#include "silhouette/contours/contour.h"
#include "silhouette/core/result.h"

namespace silhouette {

struct ContourAugmentationParams {
  // Off: train on the stored contours alone, as the paper does.
  bool enabled = true;
  bool mirror = true;
  // Fractions of the outline's height removed from below / from above; each gives one
  // variant (0.2 from below: the lower legs behind a chair; 0.15 from above: the head
  // cut by the field of view). Off by default, measured on the heldout_dev development
  // scans (docs/EVALUATION_HELDOUT.md): with those two cuts beside the mirror, 8 of 12
  // unseen persons were found but with 6 false positives in 17 scans, against 7 with 2
  // for the mirror alone: cut silhouettes teach the class to take pieces of furniture.
  std::vector<double> cuts_from_below = {};
  std::vector<double> cuts_from_above = {};
  // A variant left with less than this share of the original's area is dropped.
  double min_area_fraction = 0.5;
  Status Validate() const;
};

// The variants of `contour` (its own pixel frame), largest outer border of each;
// empty when disabled or the contour is degenerate. InvalidArgument for bad params.
Result<std::vector<Contour>> AugmentContour(const Contour& contour,
                                            const ContourAugmentationParams& params);

}  // namespace silhouette
