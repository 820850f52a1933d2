// Follows the outer borders of the white regions of a binary image, or of the parts the
// depth splitter cut them into (Suzuki-Abe, via OpenCV's findContours; Stiene 2006 Fig. 2
// step 6), and drops small ones.
// Immutable: thread-safe.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "silhouette/contours/contour.h"
#include "silhouette/contours/depth_splitter.h"
#include "silhouette/core/result.h"

namespace silhouette {

class ContourExtractor {
 public:
  struct Params {
    // Contours enclosing fewer pixels are noise for every descriptor. Our value: a
    // person at 10 m covers ~ 2000 px at 4 px/deg.
    double min_area_px = 150;
    // Fewer border points cannot be resampled meaningfully (Eigen-CSS uses 100).
    int min_points = 30;
    Status Validate() const;

    // The same least solid angle at `factor` times the pixels per degree min_area_px
    // was given for: min_area_px times factor squared. min_points stays: it is what the
    // descriptors' resampling needs, whatever the resolution (and at the default area a
    // contour has more border points anyway). REQUIRES: factor > 0.
    Params Scaled(double factor) const;
  };

  explicit ContourExtractor(const Params& params) : params_(params) {}

  // Outer contours of all regions, including regions lying inside holes of others
  // (an object seen through a gap of the wall). Ordered by decreasing area.
  Result<std::vector<Contour>> Extract(const cv::Mat1b& binary) const;
  // The outer contour of each labelled part (DepthSplitter's RegionParts: 0 none, 1..count
  // parts), followed in a mask of that part alone, so that parts touching in the image
  // stay separate contours; the same minimum sizes. Ordered by decreasing area.
  // InvalidArgument for an empty label image or a label outside [0, count].
  Result<std::vector<Contour>> ExtractParts(const RegionParts& parts) const;

 private:
  Params params_;
};

}  // namespace silhouette
