// What a labelled training pair gives a class (Byeon 2010 sec. 3, training side): the
// colour descriptor of the marked object (ColourClusterer over the mask in the left
// image), then the pair measured: from the marked mask and its match in the right image
// when a mask is given, else with that descriptor as at recognition (StereoMeasurer). Immutable
// after construction: Make() is thread-safe.
#pragma once

#include <opencv2/core.hpp>

#include "silhouette/core/result.h"
#include "silhouette/stereo/colour/colour_clusterer.h"
#include "silhouette/stereo/recognise/stereo_measurer.h"
#include "silhouette/stereo/stereo_types.h"

namespace silhouette {

class StereoExampleMaker {
 public:
  struct Params {
    ColourClusterer::Params clusterer;
    StereoMeasurer::Params measurer;
    Status Validate() const;
  };

  explicit StereoExampleMaker(const Params& params);

  // `object_mask`: CV_8UC1 over the left image, nonzero on the object; empty = the
  // clusterer's background rule (the object is what does not touch the border). With a
  // mask, the object is that mask and its match in the right image
  // (StereoMeasurer::MeasureMarked), not a fresh colour segmentation of both views; the
  // region of its colours within the mask (StereoMeasurer::FindInMark) gives
  // region_silhouette_scale_m.
  // Errors of the stages, prefixed ("colour clustering: ...", "silhouette scale: ...",
  // "right image: ..." when the marked object is not found there).
  // A pair on which the thesis's chain finds no D still gives an example, with
  // scale_m 0 and its silhouette scale.
  Result<StereoExample> Make(const StereoPair& pair, const cv::Mat& object_mask) const;

  // The mask of the object in a box of `left` (the client's other way of marking it),
  // for Make(): OpenCV's GrabCut (Rother, Kolmogorov and Blake 2004), its colour models
  // learnt from the box (probable object) and a margin around it (background), then the
  // largest connected region. A box is rarely tight, and its corners are background:
  // taken whole, it made the silhouette the box and put the wall's colour in the
  // descriptor. InvalidArgument when the box is empty, leaves the image or leaves no
  // background around it (give a mask then); FailedPrecondition when GrabCut keeps
  // nothing of the box.
  static Result<cv::Mat> MaskOfBox(const cv::Mat& left, const cv::Rect& box);

 private:
  Params params_;
  ColourClusterer clusterer_;
  StereoMeasurer measurer_;
};

}  // namespace silhouette
