// Binarises a range image with an adaptive threshold plus a global offset, then opens
// it morphologically (Stiene 2006 sec. 2, Fig. 2 steps 4-5).
// Immutable: thread-safe.
#pragma once

#include <opencv2/core.hpp>

#include "silhouette/core/result.h"
#include "silhouette/range_image/range_image.h"

namespace silhouette {

class Binariser {
 public:
  struct Params {
    // Side of the local neighbourhood (odd). Our value: about 4 deg at 4 px/deg, wide
    // enough to straddle the step between an object and a wall just behind it.
    int block_size_px = 15;
    // Global constant C of OpenCV's adaptiveThreshold (pixel on when it is brighter
    // than local mean - C). Positive C keeps homogeneous areas on, which the paper
    // gives as the reason for it; the value is ours (paper silent).
    double offset = 4.0;
    // Side of the square structuring element of the opening (sec. 2); removes
    // structures thinner than this and splits bridges a few pixels wide. 1 = off.
    // Default off, measured: on the demo scenes (person at 2-6 m, 4 px/deg) the hip and
    // neck junctions are 1-2 px wide, and the person stays one contour holding >= 70 %
    // of its pixels in 18/20 scenes with 1, 13/20 with 2 and 9/20 with 3 (the paper's
    // step as usually read). The range evaluation picks it on the mesh scenes.
    int opening_size_px = 1;
    Status Validate() const;

    // The same neighbourhood and structuring element in degrees at `factor` times the
    // pixels per degree these sizes were given for: block_size_px to the nearest odd
    // size >= 3, opening_size_px to 1 + round((opening_size_px - 1) * factor), so that
    // no opening stays none and an opening removes the same angular widths. The offset
    // is in gray levels and stays. REQUIRES: factor > 0.
    Params Scaled(double factor) const;
  };

  explicit Binariser(const Params& params) : params_(params) {}

  // Step 4: 255 where adaptiveThreshold is on AND a surface was rendered (the black
  // borders and empty space stay 0).
  Result<cv::Mat1b> Threshold(const RangeImage& image) const;
  // Step 5: morphological opening of a binary image.
  Result<cv::Mat1b> Open(const cv::Mat1b& binary) const;

 private:
  Params params_;
};

}  // namespace silhouette
