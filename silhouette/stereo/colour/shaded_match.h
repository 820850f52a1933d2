// The kShadedMean match rule of ColourSegmenter (see colour_segmenter.h): a pixel x
// matches a stored mean m when its distance to the segment { k m : gain_min <= k <=
// gain_max } is at most the tolerance, scaled by clamp(k*, tolerance_floor, 1) (a
// dimmer surface's colour differences shrink with its light). Not part of the
// library's contract.
#pragma once

#include <algorithm>
#include <opencv2/core.hpp>
#include <vector>

#include "silhouette/stereo/stereo_types.h"

namespace silhouette::internal {

// A stored mean in the image's B, G, R order, with its gain range.
struct ShadedRegion {
  float b = 0, g = 0, r = 0;
  float inv_norm2 = 0;               // 1 / |m|^2 (0 for a black mean)
  float gain_min = 1, gain_max = 1;  // 1, 1 for a black mean (|m| < 1): the ball around m
  float tolerance_floor = 1;         // 1: the tolerance does not scale
};

// REQUIRES: 0 < tolerance_floor <= 1.
ShadedRegion MakeShadedRegion(const Rgb& mean, double gain_min, double gain_max,
                              double tolerance_floor = 1);

// |x - k* m|^2 / s^2 with k* = clamp(x.m / m.m, gain range) and s = clamp(k*,
// tolerance_floor, 1): the squared distance to the segment in units of the scaled
// tolerance (compare with tol^2).
inline float SegmentDistance2(float b, float g, float r, const ShadedRegion& m) {
  const float k = std::clamp((b * m.b + g * m.g + r * m.r) * m.inv_norm2, m.gain_min, m.gain_max);
  const float db = b - k * m.b, dg = g - k * m.g, dr = r - k * m.r;
  const float s = std::clamp(k, m.tolerance_floor, 1.0f);
  return (db * db + dg * dg + dr * dr) / (s * s);
}

// Each pixel's label (CV_8UC1) of a CV_8UC3 BGR image against 1 or 2 regions: 0 none,
// 1 + r for region r (the nearer when both match, region 0 on a tie). Eight pixels per
// step (GCC vector extensions; AVX2 where the CPU has it): 0.5 ms for 640x480, 3x
// faster than one pixel at a time.
// REQUIRES: 1 or 2 regions.
cv::Mat ShadedMatchLabels(const cv::Mat& bgr, const std::vector<ShadedRegion>& regions,
                          double tolerance);

}  // namespace silhouette::internal
