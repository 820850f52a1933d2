#include "silhouette/contours/contour.h"

#include <opencv2/imgproc.hpp>

namespace silhouette {

std::vector<cv::Point2f> ToFloatPoints(const Contour& contour) {
  std::vector<cv::Point2f> out;
  out.reserve(contour.points.size());
  for (const cv::Point& p : contour.points)
    out.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
  return out;
}

cv::Mat1b ContourMask(const Contour& contour, cv::Size image_size) {
  cv::Mat1b mask = cv::Mat1b::zeros(image_size);
  if (contour.points.empty() || image_size.area() <= 0) return mask;
  // The border pixels belong to the region (findContours follows region pixels), so the
  // filled polygon is drawn together with its outline.
  const std::vector<std::vector<cv::Point>> polygons = {contour.points};
  cv::drawContours(mask, polygons, 0, cv::Scalar(255), cv::FILLED, cv::LINE_8);
  return mask;
}

}  // namespace silhouette
