// Dense disparities of the left view of a rectified pair at reduced size (ours): what
// BackgroundCut needs to tell a textured wall or floor behind an object from the object.
// OpenCV's semi-global matcher (H. Hirschmueller, "Stereo processing by semiglobal
// matching and mutual information", PAMI 30(2), 2008; its three-way variant) on each
// image's brightest channel: on a red floor the grey image keeps little of the red
// channel's texture. A non-textured object gets few reliable disparities of its own;
// the texture map says where a disparity can be trusted. Pure function: thread-safe.
#pragma once

#include <opencv2/core.hpp>
#include <optional>

#include "silhouette/core/result.h"

namespace silhouette {

struct SceneDisparityParams {
  // The images are shrunk by this factor first. Ours, measured with a prototype on the 93
  // measured development leaks (those it brought within errorP 30, and one view's cost
  // on one core): half size 45-54 and 10-13 ms, a third 35 and 4-6 ms, a quarter 28.
  int shrink = 2;
  // Full-size disparity range searched, px. It must hold the wall and floor behind an
  // object, not the object (untextured, it has few disparities of its own). Ours: 192 px
  // is a surface 0.33 m from a 12 cm / 525 px rig; the prototype cut 50 leaks with it,
  // 54 with 160, 52 with 128 (three-way SGBM), and 320 px cost twice as much.
  int max_disparity_px = 192;
  // SGBM's matching block, px (odd, at the shrunk size). Ours: 5 keeps an object's edge
  // within ~2 px; larger blocks smear the wall's disparity onto the object.
  int block_px = 5;
  // SGBM's uniqueness margin, percent: the prototype cut 45 leaks with 5, 44 with 10-15.
  int uniqueness_percent = 5;
  // Window (px, odd, shrunk size) of the texture map's mean gradient. Ours: 3, so that
  // only an edge's own pixels count as textured; with 9 the wall's disparity crept 4 px
  // into an object's edge and the cut took it (development: 84.9 % correct with 3, 84.5 %
  // with 9; a drawn box kept with IoU 0.77 with 9, above 0.9 with 3).
  int texture_window_px = 3;
  // A pixel is textured, and its disparity trusted, when its texture is at least
  // max(min_texture, texture_noise_factor * the image's noise sigma). Ours: at half size a
  // sigma-2 sensor's noise alone gives a mean |Sobel| of ~2.8; 6 is twice that, and the
  // factor keeps the ratio for noisier cameras.
  double min_texture = 6.0;
  double texture_noise_factor = 3.0;
  Status Validate() const;
};

struct SceneDisparity {
  int shrink = 1;
  // CV_8UC1 at the shrunk size: the brightest channel of each view, as matched.
  cv::Mat left_image, right_image;
  // CV_32F at the shrunk size: the disparity (shrunk px) of each left pixel, <= 0 where
  // the matcher found none.
  cv::Mat disparity;
  // CV_32F at the shrunk size: the mean |horizontal gradient| (Sobel, grey levels) over
  // texture_window_px of the left's brightest channel: where a disparity can be trusted.
  cv::Mat texture;
  // The texture a pixel needs for its disparity to be trusted (see min_texture).
  double min_texture = 0;
  // Whether (x, y) at the shrunk size has a disparity that can be trusted.
  bool Trusted(int x, int y) const {
    return disparity.at<float>(y, x) > 0 && texture.at<float>(y, x) >= min_texture;
  }
};

// `left`, `right`: the pair's CV_8UC3 images of one size; `noise_sigma`: the left image's
// EstimateImageNoise (< 0: unknown, min_texture alone). `region` (full-size left-image
// pixels; nullopt: all): only its pixels get disparities, the rest is 0 (none); the cost
// follows the region's rows and columns. InvalidArgument for bad params or images.
Result<SceneDisparity> ComputeSceneDisparity(const cv::Mat& left, const cv::Mat& right,
                                             double noise_sigma,
                                             const SceneDisparityParams& params = {},
                                             std::optional<cv::Rect> region = std::nullopt);

// InvalidArgument unless `mask` is a non-empty CV_8UC1 region of the full-size left image
// and `scene`'s maps are consistent and of the mask's size divided by its shrink.
Status CheckRegionFitsScene(const cv::Mat& mask, const SceneDisparity& scene);

// `mask` (CV_8UC1, full size) at the scene's size, 255 inside.
cv::Mat ShrinkToScene(const cv::Mat& mask, const SceneDisparity& scene);

}  // namespace silhouette
