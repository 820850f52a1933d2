#include "silhouette/stereo/colour/image_noise.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "silhouette/stereo/colour/colour_image.h"

namespace silhouette {

Result<double> EstimateImageNoise(const cv::Mat& bgr) {
  SILHOUETTE_RETURN_IF_ERROR(internal::CheckBgrImage(bgr, "image_noise"));
  constexpr int kBlock = 8;
  if (bgr.cols < kBlock || bgr.rows < kBlock) {
    return Status::InvalidArgument("image_noise: image must be at least 8 x 8, got " +
                                   std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows));
  }
  static const cv::Mat1f kMask = (cv::Mat1f(3, 3) << 1, -2, 1, -2, 4, -2, 1, -2, 1);
  cv::Mat response;
  cv::filter2D(bgr, response, CV_32F, kMask, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  response = cv::abs(response);
  // Block means of |I * N| over the three channels (area averaging is a block mean).
  cv::Mat blocks;
  cv::resize(response, blocks, cv::Size(bgr.cols / kBlock, bgr.rows / kBlock), 0, 0,
             cv::INTER_AREA);
  std::vector<float> values;
  values.reserve(blocks.total());
  for (int y = 0; y < blocks.rows; ++y) {
    const cv::Vec3f* row = blocks.ptr<cv::Vec3f>(y);
    for (int x = 0; x < blocks.cols; ++x) values.push_back((row[x][0] + row[x][1] + row[x][2]) / 3);
  }
  auto tenth = values.begin() + values.size() / 10;
  std::nth_element(values.begin(), tenth, values.end());
  return static_cast<double>(*tenth) * std::sqrt(std::numbers::pi / 2) / 6;
}

}  // namespace silhouette
