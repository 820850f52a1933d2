// The sensor noise of a colour image, for a colour tolerance that follows the camera:
// Immerkaer's estimator (J. Immerkaer, "Fast noise variance estimation", CVIU 64(2),
// 1996): sigma = sqrt(pi / 2) / 6 * mean |I * N| with N = [1 -2 1; -2 4 -2; 1 -2 1],
// the difference of two Laplacians that cancels any locally planar image. Ours: taken
// per 8 x 8 block, channels averaged, and the 10th percentile of the blocks kept, so
// that textured walls and edges (which the estimator counts as noise) do not inflate it:
// the smoothest tenth of a room is a wall or a non-textured object. Measured: 1.8 on
// our renderer's sigma-2 images, 1.3-2.2 on the Middlebury pairs. Pure function:
// thread-safe.
#pragma once

#include <opencv2/core.hpp>

#include "silhouette/core/result.h"

namespace silhouette {

// The noise standard deviation (grey levels per channel) of `bgr` (CV_8UC3, at least
// 8 x 8). InvalidArgument for an empty, smaller or non-CV_8UC3 image.
Result<double> EstimateImageNoise(const cv::Mat& bgr);

}  // namespace silhouette
