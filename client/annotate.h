// Draws a recognition answer over the range image it came from (CLI --annotate).
#pragma once

#include <string>

#include "silhouette/core/status.h"
#include "silhouette/v1/silhouette.pb.h"

namespace silhouette {

// Writes a colour PNG of view `view_index`: every contour thin and blue, detections
// thick and green with their class and score. InvalidArgument when the response has
// no range image for that view (request it with return_range_image).
Status WriteAnnotatedImage(const v1::RecognizeScanResponse& response, int view_index,
                           const std::string& path);

}  // namespace silhouette
