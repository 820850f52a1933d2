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
  // The images are shrunk by this factor first. Ours: SGBM over 320 disparities at full
  // size costs ~150 ms; at half size ~13 ms, and a wall's 1 cm texture still
  // gives most of its pixels a disparity (at a third, the leaks cut fell from 45 to 35
  // of 93 development pairs).
  int shrink = 2;
  // Full-size disparity range searched, px. It must hold the wall and floor behind an
  // object, not the object (untextured, it has few disparities of its own). Ours: 192 px
  // is a surface 0.33 m from a 12 cm / 525 px rig; on the development split's leaks it
  // cut as many as 320 px (46 and 45 of 93) at 2/3 of the time.
  int max_disparity_px = 192;
  // SGBM's matching block, px (odd, at the shrunk size). Ours: 5 keeps an object's edge
  // within ~2 px; larger blocks smear the wall's disparity onto the object.
  int block_px = 5;
  // SGBM's uniqueness margin, percent: 5 kept 45 of 93 leaks cut, 10-15 kept 44.
  int uniqueness_percent = 5;
  // Window (px, odd, shrunk size) of the texture map's mean gradient. Ours: 9 spans two
  // or three of a wall's 1 cm texture cells at 2-3 m.
  int texture_window_px = 3;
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
};

// `left`, `right`: the pair's CV_8UC3 images of one size. `region` (full-size left-image
// pixels; nullopt: all): only its pixels get disparities, the rest is 0 (none); the cost
// follows the region's rows and columns. InvalidArgument for bad params or images.
Result<SceneDisparity> ComputeSceneDisparity(const cv::Mat& left, const cv::Mat& right,
                                             const SceneDisparityParams& params = {},
                                             std::optional<cv::Rect> region = std::nullopt);

}  // namespace silhouette
