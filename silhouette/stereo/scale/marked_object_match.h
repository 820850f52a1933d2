// Where the object a user marked in the left image of a rectified pair lies in the right
// image (ours): the mask is slid along its rows, over the disparities the pair allows,
// and the shift at which the right image's colours under it differ least from the left
// image's is the object's disparity. The right mask is the left one at that shift. A
// registration then measures the silhouette scale from the mask the user gave and its
// match, instead of segmenting the object afresh in both views from a colour
// descriptor, which on another renderer's textured rooms found the wrong region or
// none (docs/EVALUATION_STEREO.md, "heldout_dev through the API"). One shift for the
// whole mask: the object's depth extent is small against its distance, and the
// silhouette scale takes its depth from the shift. Pure function: thread-safe.
#pragma once

#include <opencv2/core.hpp>

#include "silhouette/core/result.h"

namespace silhouette {

struct MarkedObjectMatchParams {
  // Disparities tried, px (SilhouetteScale::Params' range).
  int min_disparity_px = 1;
  int max_disparity_px = 320;
  // Mask pixels compared at most, spread evenly over the mask: 320 shifts of a 300k-pixel
  // mask would cost ~100 M differences; a few thousand pixels already fix the minimum.
  int max_samples = 6000;
  // The best shift's mean colour difference (mean over the sampled pixels of the sum of
  // the three channels' absolute differences, 0-765) above which the object is not seen
  // in the right image (hidden there, outside it, or the pair is not rectified). Ours: a
  // Lambertian surface seen by two cameras 12 cm apart differs by a few levels per
  // channel; 60 leaves room for shading and sensor noise.
  double max_mean_difference = 60.0;
  Status Validate() const;
};

struct MarkedObjectMatch {
  int disparity_px = 0;        // the best shift: the right mask is the left one this far left
  double mean_difference = 0;  // at that shift (see max_mean_difference)
  cv::Mat right_mask;          // CV_8UC1, 255 on the object in the right image
};

// `left`, `right`: CV_8UC3 of one size; `left_mask`: CV_8UC1 of that size, nonzero on the
// object. InvalidArgument for bad params, images or an empty mask; FailedPrecondition
// when no shift leaves a pixel of the mask in the right image or the best one differs by
// more than max_mean_difference (the message gives both and says what to change).
Result<MarkedObjectMatch> MatchMarkedObject(const cv::Mat& left, const cv::Mat& right,
                                            const cv::Mat& left_mask,
                                            const MarkedObjectMatchParams& params = {});

}  // namespace silhouette
