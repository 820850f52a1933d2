#include "silhouette/contours/binariser.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>

namespace silhouette {

Status Binariser::Params::Validate() const {
  if (block_size_px < 3 || block_size_px % 2 == 0) {
    return Status::InvalidArgument("block_size_px: must be odd and >= 3, got " +
                                   std::to_string(block_size_px));
  }
  if (!std::isfinite(offset)) {
    std::ostringstream s;
    s << "offset: must be finite, got " << offset;
    return Status::InvalidArgument(s.str());
  }
  if (opening_size_px < 1) {
    return Status::InvalidArgument("opening_size_px: must be >= 1 (1 = no opening), got " +
                                   std::to_string(opening_size_px));
  }
  return Status::Ok();
}

Binariser::Params Binariser::Params::Scaled(double factor) const {
  Params p = *this;
  const double block = block_size_px * factor;
  // Nearest odd integer: odd numbers are 2k + 1.
  p.block_size_px = std::max(3, 2 * static_cast<int>(std::lround((block - 1.0) / 2.0)) + 1);
  p.opening_size_px =
      std::max(1, 1 + static_cast<int>(std::lround((opening_size_px - 1) * factor)));
  return p;
}

Result<cv::Mat1b> Binariser::Threshold(const RangeImage& image) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  if (image.gray.empty()) return Status::InvalidArgument("image.gray: empty");
  try {
    // On where gray > local mean - offset. Near is bright, so at a step the near side
    // (raising its neighbours' mean) stays on and the far side next to it goes off;
    // the black borders drag the mean down, keeping the rim of each object on.
    cv::Mat1b binary;
    cv::adaptiveThreshold(image.gray, binary, 255, cv::ADAPTIVE_THRESH_MEAN_C, cv::THRESH_BINARY,
                          params_.block_size_px, params_.offset);
    // Empty space is never an object, whatever its neighbourhood (gray > 0 is 255/0).
    for (int r = 0; r < binary.rows; ++r) {
      uint8_t* b = binary[r];
      const uint8_t* g = image.gray[r];
      for (int c = 0; c < binary.cols; ++c) b[c] = g[c] != 0 ? b[c] : 0;
    }
    return binary;
  } catch (const cv::Exception& e) {
    return Status::Internal(std::string("Binariser::Threshold: ") + e.what());
  }
}

Result<cv::Mat1b> Binariser::Open(const cv::Mat1b& binary) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  if (binary.empty()) return Status::InvalidArgument("binary: empty");
  if (params_.opening_size_px == 1) return cv::Mat1b(binary.clone());
  try {
    const cv::Mat kernel = cv::getStructuringElement(
        cv::MORPH_RECT, cv::Size(params_.opening_size_px, params_.opening_size_px));
    cv::Mat1b opened;
    cv::morphologyEx(binary, opened, cv::MORPH_OPEN, kernel);
    return opened;
  } catch (const cv::Exception& e) {
    return Status::Internal(std::string("Binariser::Open: ") + e.what());
  }
}

}  // namespace silhouette
