// A colour region of the left view cut free of the textured wall or floor it joined (ours). Where a
// room surface wears a shade of the object's colours and touches it in the image, the colour
// segmentation takes both (a "leak": on the development split, 98 of 1100 true classes
// measured 1.9-5x too large). Colour, edges and texture alone cannot separate them;
// depth can. The surface is textured and lies on a plane of disparities, the flat-painted
// object stands in front of it with few disparities of its own. So: the disparity
// planes (d = a x + b y + c, RANSAC) that explain enough of the region's textured
// pixels are the background; every textured pixel not clearly nearer than them (on the
// plane, or matched nowhere: the wall strip the object hides from the other camera, or
// matching the other view better at the plane's disparity than at its own: the wall
// beside an object's edge takes the edge's disparity in the matcher's block) is
// dropped, with a margin; of what is left, the part with the most pixels nearer than the
// planes (the object's own edges) is kept and grown back over what the margin took that
// was not background itself, and one pixel more. This is a plane of disparities in the
// image (d = a x + b y + c), not SupportPlaneFinder's 3D floor of a scan. Pure function:
// thread-safe.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>

#include "silhouette/core/result.h"
#include "silhouette/stereo/depth/scene_disparity.h"

namespace silhouette {

struct BackgroundCutParams {
  // A plane is background when it explains at least this share of the region's pixels.
  // Ours: 0.2 leaves an object's own painted edges (a few percent) alone.
  double min_plane_fraction = 0.2;
  // Distance (px at the disparity map's size) within which a disparity lies on a plane,
  // and by which it must be nearer to count as the object's. Ours: SGBM's sub-pixel
  // error on a noise texture is ~0.3 px; 1 px is 3 of them.
  double plane_tolerance_px = 1.0;
  // Background planes fitted at most: a wall and the floor.
  int max_planes = 2;
  // RANSAC samples per plane, and their seed (fixed: one answer per input).
  int ransac_iterations = 200;
  uint32_t seed = 1;
  // Samples a plane is scored on at most, spread evenly over the region's: a wall region
  // holds ~50k; 2000 fix a plane's share within ~1 %, at 1/25 of the cost.
  int max_ransac_samples = 2000;
  // A pixel is textured, and its disparity trusted, when its texture (SceneDisparity's
  // map) is at least max(min_texture, texture_noise_factor * the image's noise sigma).
  // Ours: at half size a sigma-2 sensor's noise alone gives a mean |Sobel| of ~2.8; 6 is
  // twice that, and the factor keeps the ratio for noisier cameras.
  double min_texture = 6.0;
  double texture_noise_factor = 3.0;
  // The margin (px at the map's size) around dropped pixels, and by which the kept part
  // grows back within the region: SGBM's block smears the wall's disparity ~2 px onto
  // the object.
  int margin_px = 2;
  Status Validate() const;
};

struct BackgroundCut {
  cv::Mat mask;    // CV_8UC1 at the region's size: the region without its background
  int planes = 0;  // background planes found (0: the region is returned as it is)
};

// `mask`: the region (CV_8UC1, nonzero inside) in full-size left-image pixels; `scene`:
// the pair's SceneDisparity; `noise_sigma`: the left image's EstimateImageNoise
// (negative: unknown, min_texture alone). InvalidArgument for bad params or maps that do
// not fit the mask.
Result<BackgroundCut> CutBackground(const cv::Mat& mask, const SceneDisparity& scene,
                                    double noise_sigma, const BackgroundCutParams& params = {});

}  // namespace silhouette
