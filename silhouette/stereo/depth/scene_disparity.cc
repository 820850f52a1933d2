#include "silhouette/stereo/depth/scene_disparity.h"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <vector>

namespace silhouette {
namespace {

// The brightest of the three channels, shrunk.
cv::Mat BrightestChannel(const cv::Mat& bgr, int shrink) {
  std::vector<cv::Mat> c;
  cv::split(bgr, c);
  cv::Mat v = cv::max(cv::max(c[0], c[1]), c[2]);
  if (shrink > 1) {
    cv::resize(v, v, cv::Size(std::max(1, v.cols / shrink), std::max(1, v.rows / shrink)), 0, 0,
               cv::INTER_AREA);
  }
  return v;
}

cv::Mat Texture(const cv::Mat& v, int block) {
  cv::Mat gx;
  cv::Sobel(v, gx, CV_32F, 1, 0, 3);
  gx = cv::abs(gx);
  cv::blur(gx, gx, cv::Size(block, block));
  return gx;
}

// Disparities of the left view's pixels (CV_32F, <= 0: none) from shrunk brightest
// channels, padded on the left by `pad` columns. SGBM leaves the first `disparities`
// columns of its input without one: the caller starts the input that far left of the
// first column it wants, padding where the image ends.
cv::Mat Disparities(const cv::Mat& left, const cv::Mat& right, int disparities, int pad,
                    const SceneDisparityParams& p) {
  cv::Mat a, b;
  cv::copyMakeBorder(left, a, 0, 0, pad, 0, cv::BORDER_REPLICATE);
  cv::copyMakeBorder(right, b, 0, 0, pad, 0, cv::BORDER_REPLICATE);
  const int area = p.block_px * p.block_px;
  // P1, P2: OpenCV's suggested smoothness penalties for one channel.
  cv::Ptr<cv::StereoSGBM> sgbm =
      cv::StereoSGBM::create(0, disparities, p.block_px, 8 * area, 32 * area, 1, 31,
                             p.uniqueness_percent, 0, 0, cv::StereoSGBM::MODE_SGBM_3WAY);
  cv::Mat d16;
  sgbm->compute(a, b, d16);
  cv::Mat d;
  d16(cv::Rect(pad, 0, left.cols, left.rows)).convertTo(d, CV_32F, 1.0 / 16);
  return d;
}

}  // namespace

Status SceneDisparityParams::Validate() const {
  if (shrink < 1 || shrink > 8) return Status::InvalidArgument("shrink: must be in [1, 8]");
  if (max_disparity_px < 16 || max_disparity_px > 2048) {
    return Status::InvalidArgument("max_disparity_px: must be in [16, 2048]");
  }
  if (block_px < 3 || block_px > 21 || block_px % 2 == 0) {
    return Status::InvalidArgument("block_px: must be odd, in [3, 21]");
  }
  if (texture_window_px < 1 || texture_window_px > 31 || texture_window_px % 2 == 0) {
    return Status::InvalidArgument("texture_window_px: must be odd, in [1, 31]");
  }
  if (!(min_texture >= 0) || !(texture_noise_factor >= 0) || !std::isfinite(min_texture) ||
      !std::isfinite(texture_noise_factor)) {
    return Status::InvalidArgument("min_texture, texture_noise_factor: must be >= 0");
  }
  if (uniqueness_percent < 0 || uniqueness_percent > 100) {
    return Status::InvalidArgument("uniqueness_percent: must be in [0, 100]");
  }
  return Status::Ok();
}

Result<SceneDisparity> ComputeSceneDisparity(const cv::Mat& left, const cv::Mat& right,
                                             double noise_sigma, const SceneDisparityParams& params,
                                             std::optional<cv::Rect> region) {
  SILHOUETTE_RETURN_IF_ERROR(params.Validate());
  if (left.empty() || left.type() != CV_8UC3 || right.type() != CV_8UC3 ||
      left.size() != right.size()) {
    return Status::InvalidArgument("left, right: need two 8-bit BGR images of one size");
  }
  const cv::Mat l = BrightestChannel(left, params.shrink);
  const cv::Mat r = BrightestChannel(right, params.shrink);
  // SGBM's range is a multiple of 16.
  const int disparities = (params.max_disparity_px / params.shrink + 15) / 16 * 16;
  const cv::Rect all(0, 0, l.cols, l.rows);
  cv::Rect wanted = all;
  if (region) {
    // The region at the shrunk size, with the matching block's margin.
    const int s = params.shrink, m = params.block_px;
    wanted =
        cv::Rect(cv::Point(region->x / s - m, region->y / s - m),
                 cv::Point((region->br().x + s - 1) / s + m, (region->br().y + s - 1) / s + m)) &
        all;
  }
  SceneDisparity out;
  out.shrink = params.shrink;
  out.disparity = cv::Mat::zeros(l.size(), CV_32F);
  if (!wanted.empty()) {
    // The right view shows the region's pixels up to `disparities` further left.
    const int x0 = std::max(0, wanted.x - disparities);
    const cv::Rect input(x0, wanted.y, wanted.br().x - x0, wanted.height);
    const int pad = disparities - (wanted.x - x0);
    const cv::Mat d = Disparities(l(input), r(input), disparities, pad, params);
    const cv::Rect inside(wanted.x - x0, 0, wanted.width, wanted.height);
    d(inside).copyTo(out.disparity(wanted));
  }
  out.left_image = l;
  out.right_image = r;
  out.texture = Texture(l, params.texture_window_px);
  out.min_texture =
      std::max(params.min_texture, noise_sigma > 0 ? params.texture_noise_factor * noise_sigma : 0);
  return out;
}

Status CheckRegionFitsScene(const cv::Mat& mask, const SceneDisparity& scene) {
  if (mask.empty() || mask.type() != CV_8UC1) {
    return Status::InvalidArgument("mask: need a non-empty 8-bit single-channel mask");
  }
  const cv::Size full_size = mask.size();
  const cv::Mat& d = scene.disparity;
  if (d.type() != CV_32F || scene.texture.type() != CV_32F || d.size() != scene.texture.size() ||
      scene.left_image.type() != CV_8UC1 || scene.right_image.type() != CV_8UC1 ||
      scene.left_image.size() != d.size() || scene.right_image.size() != d.size() ||
      scene.shrink < 1 || d.cols != std::max(1, full_size.width / scene.shrink) ||
      d.rows != std::max(1, full_size.height / scene.shrink)) {
    return Status::InvalidArgument(
        "scene: need disparity, texture and image maps of the mask's size divided by shrink");
  }
  return Status::Ok();
}

cv::Mat ShrinkToScene(const cv::Mat& mask, const SceneDisparity& scene) {
  cv::Mat shrunk;
  cv::resize(mask != 0, shrunk, scene.disparity.size(), 0, 0, cv::INTER_AREA);
  return shrunk > 127;
}

}  // namespace silhouette
