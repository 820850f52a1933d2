// Draws a stereo recognition answer over the pair it came from (CLI `stereo recognize
// --annotate`); the range pipeline's picture is client/annotate.h.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "silhouette/core/status.h"
#include "silhouette/v1/silhouette.pb.h"

namespace silhouette {

// Writes a PNG of the left and right images side by side: the outline of the object's
// mask (green; when the response carries one, see return_mask) and its box (yellow) on
// the left, each matched curve feature as a circle in both views joined by a line, and
// the answer with its 3D scale. `left`, `right`: CV_8UC3, the same size. InvalidArgument
// for a bad mask in the response or a file that cannot be written.
Status WriteStereoAnnotation(const cv::Mat& left, const cv::Mat& right,
                             const v1::RecognizeStereoResponse& response, const std::string& path);

}  // namespace silhouette
