// A closed outer contour in range-image pixel coordinates.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace silhouette {

struct Contour {
  std::vector<cv::Point> points;  // border pixels in following order (OpenCV)
  double area_px = 0;             // enclosed area (cv::contourArea)
  cv::Rect bbox;
};

// Float copy of the points, the form the descriptors take.
std::vector<cv::Point2f> ToFloatPoints(const Contour& contour);

// Mask (CV_8U, 255 inside incl. border) of the contour, same size as `image_size`.
cv::Mat1b ContourMask(const Contour& contour, cv::Size image_size);

}  // namespace silhouette
