// Checks and filtering shared by the colour stages (ModelPalette, ColourClusterer,
// ColourSegmenter). Not part of the library's contract.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "silhouette/core/result.h"

namespace silhouette::internal {

// OK for a non-empty CV_8UC3 image; else InvalidArgument "<who>: empty image" or
// "<who>: image must be CV_8UC3 (BGR), got 8UC1".
Status CheckBgrImage(const cv::Mat& bgr, const std::string& who);

// OK for 0 or 1 (no filter) or an odd aperture 3..15; else InvalidArgument naming `field`.
Status CheckMedianAperture(int aperture, const std::string& field);

// `bgr` median filtered with `aperture` (itself, shared, when aperture <= 1).
// REQUIRES: CheckBgrImage and CheckMedianAperture passed.
cv::Mat MedianSmoothed(const cv::Mat& bgr, int aperture);

}  // namespace silhouette::internal
