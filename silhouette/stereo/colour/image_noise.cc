#include "silhouette/stereo/colour/image_noise.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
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
  // N = [1 -2 1]^T [1 -2 1]: separable. |I * N| <= 16 * 255 and a block's sum <= 192 * 4080,
  // exact in 16 and 32 bits: ~3 times faster than filter2D with the 3 x 3 kernel, itself
  // 2.5 times faster than in floats (the recogniser runs it on both views of every pair).
  static const cv::Mat1f kSecondDifference = (cv::Mat1f(3, 1) << 1, -2, 1);
  cv::Mat response;
  cv::sepFilter2D(bgr, response, CV_16S, kSecondDifference, kSecondDifference, cv::Point(-1, -1), 0,
                  cv::BORDER_REPLICATE);
  // Block means of |I * N| over the three channels, whole 8 x 8 blocks.
  const int cols = bgr.cols / kBlock, rows = bgr.rows / kBlock;
  std::vector<int> sums(static_cast<size_t>(cols) * rows, 0);
  for (int y = 0; y < rows * kBlock; ++y) {
    const int16_t* row = response.ptr<int16_t>(y);
    int* block = &sums[static_cast<size_t>(y / kBlock) * cols];
    for (int x = 0; x < cols; ++x) {
      int sum = 0;
      for (int k = 0; k < kBlock * 3; ++k) sum += std::abs(row[x * kBlock * 3 + k]);
      block[x] += sum;
    }
  }
  std::vector<float> values(sums.size());
  for (size_t i = 0; i < sums.size(); ++i) {
    values[i] = static_cast<float>(sums[i]) / (kBlock * kBlock * 3);
  }
  auto tenth = values.begin() + values.size() / 10;
  std::nth_element(values.begin(), tenth, values.end());
  return static_cast<double>(*tenth) * std::sqrt(std::numbers::pi / 2) / 6;
}

}  // namespace silhouette
