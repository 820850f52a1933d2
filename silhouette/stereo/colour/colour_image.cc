#include "silhouette/stereo/colour/colour_image.h"

#include <opencv2/imgproc.hpp>

namespace silhouette::internal {

Status CheckBgrImage(const cv::Mat& bgr, const std::string& who) {
  if (bgr.empty()) return Status::InvalidArgument(who + ": empty image");
  if (bgr.type() != CV_8UC3) {
    return Status::InvalidArgument(who + ": image must be CV_8UC3 (BGR), got " +
                                   cv::typeToString(bgr.type()));
  }
  return Status::Ok();
}

Status CheckMedianAperture(int aperture, const std::string& field) {
  if (aperture <= 1 && aperture >= 0) return Status::Ok();
  if (aperture >= 3 && aperture <= 15 && aperture % 2 == 1) return Status::Ok();
  return Status::InvalidArgument(field + ": must be 0, 1 or odd in [3, 15], got " +
                                 std::to_string(aperture));
}

cv::Mat MedianSmoothed(const cv::Mat& bgr, int aperture) {
  if (aperture <= 1) return bgr;
  cv::Mat out;
  cv::medianBlur(bgr, out, aperture);
  return out;
}

}  // namespace silhouette::internal
