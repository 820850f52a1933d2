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
  // variant. A fifth of a standing person is the lower legs behind a chair or table
  // edge; a sixth from above is the head cut by the sensor's field of view.
  std::vector<double> cuts_from_below = {0.2};
  std::vector<double> cuts_from_above = {0.15};
  // A variant left with less than this share of the original's area is dropped.
  double min_area_fraction = 0.5;
  Status Validate() const;
};

// The variants of `contour` (its own pixel frame), largest outer border of each;
// empty when disabled or the contour is degenerate. InvalidArgument for bad params.
Result<std::vector<Contour>> AugmentContour(const Contour& contour,
                                            const ContourAugmentationParams& params);

}  // namespace silhouette
