// The limits the fuzz targets convert requests under: the server's defaults, with
// smaller scans and images, so that inputs claiming the largest sizes the server
// accepts do not make each run allocate ~50 MB (the checks are the same code).
#pragma once

#include "proto/convert.h"

namespace silhouette {

inline const ConvertLimits kFuzzLimits = [] {
  ConvertLimits limits;
  limits.max_points = 1 << 16;
  limits.max_image_pixels = 1 << 18;
  return limits;
}();

}  // namespace silhouette
