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
// was not background itself, and one pixel more (DisparityPlanes). Pure function:
// thread-safe.
#pragma once

#include <opencv2/core.hpp>

#include "silhouette/core/result.h"
#include "silhouette/stereo/depth/disparity_planes.h"
#include "silhouette/stereo/depth/scene_disparity.h"

namespace silhouette {

struct BackgroundCutParams {
  // The background planes, fitted on the region's own pixels.
  DisparityPlaneParams planes;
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
// the pair's SceneDisparity. InvalidArgument for bad params or maps that do
// not fit the mask.
Result<BackgroundCut> CutBackground(const cv::Mat& mask, const SceneDisparity& scene,
                                    const BackgroundCutParams& params = {});

}  // namespace silhouette
