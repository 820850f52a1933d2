// The thesis's measurement of one object in a rectified stereo pair (Byeon 2010 sec.
// 3.1-3.3), the part training and recognition share: the colour descriptor segments
// the object in both images (ColourSegmenter), curve features are found on each
// boundary (CurveFeatureDetector), matched along the rows (StereoMatcher) and
// triangulated, and the object's 3D scale D is their largest pairwise distance
// (ObjectScale). Beside the thesis's D, the silhouette scale (SilhouetteScale, ours) is
// measured from the two masks; it also decides whether the pair is rectified. The right
// image is segmented only in the band the object can occupy
// on a rectified pair: the left box's rows (plus the matcher's row tolerance) and its
// columns shifted by up to the largest disparity; the smallest-object rule still counts
// the whole image. Immutable after construction: Measure() is thread-safe.
#pragma once

#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "silhouette/core/result.h"
#include "silhouette/core/stage_timer.h"
#include "silhouette/stereo/colour/colour_segmenter.h"
#include "silhouette/stereo/curves/curve_feature_detector.h"
#include "silhouette/stereo/match/stereo_matcher.h"
#include "silhouette/stereo/scale/marked_object_match.h"
#include "silhouette/stereo/scale/object_scale.h"
#include "silhouette/stereo/scale/silhouette_scale.h"
#include "silhouette/stereo/stereo_calibration.h"

namespace silhouette {

// A rectified pair with its calibration: what a robot sends.
struct StereoPair {
  cv::Mat left, right;  // CV_8UC3 BGR, the same size
  StereoCalibration calibration;
};

// InvalidArgument naming the image ("left: empty image", "right: 640x480, left is
// 320x240") or the calibration field; also when the calibration is for another size.
Status ValidateStereoPair(const StereoPair& pair);

// What every class's search of one pair shares, computed once per pair
// (StereoMeasurer::PreparePair): the sensor noise of each image (EstimateImageNoise;
// negative: none), which sets the colour segmenter's tolerance, and the left image as
// the segmenter matches it (ColourSegmenter::Smoothed; empty: smoothed at each search).
// Eleven classes smoothed the same left image eleven times, ~0.2 ms each at 640x480.
struct StereoPairPrep {
  double left_sigma = -1, right_sigma = -1;
  cv::Mat left_smoothed;
};

struct StereoMeasurement {
  ColourSegmentation left, right;
  SilhouetteScaleMeasurement silhouette;  // always measured
  // The thesis's chain (curve features, matches, D). When a stage of it failed (too few
  // features on a smooth object, no match), thesis_status says which and why, and the
  // stages after it are empty: the silhouette scale still stands.
  Status thesis_status;
  std::vector<CurveFeature> left_features, right_features;
  std::vector<StereoMatch> matches;
  ObjectScaleMeasurement scale;  // D; meaningful when thesis_status is OK
};

class StereoMeasurer {
 public:
  struct Params {
    ColourSegmenter::Params segmenter;
    CurveFeatureDetector::Params curves;
    StereoMatcher::Params matcher;
    // Ours: matches more than 0.75 m in depth from their median are dropped before D.
    // On rendered pairs a single wrong match made the lamp's D 34.7 m instead of ~1 m;
    // 0.75 m keeps the depth extent of the catalogue's largest objects (a table seen
    // obliquely: ~1.2 m front to back, +-0.6 m about the median). The thesis keeps
    // every match (0).
    ObjectScale::Params scale = {.max_depth_from_median_m = 0.75};
    SilhouetteScale::Params silhouette;
    // Registration with a marked object (MeasureMarked).
    MarkedObjectMatchParams marked;
    Status Validate() const;
  };

  explicit StereoMeasurer(const Params& params);

  // The object of `colour` in `pair`. Errors (with the stage as prefix): InvalidArgument
  // for a bad pair or Params; NotFound when the colours are not in the left or the right
  // image; FailedPrecondition when the silhouettes say the pair is unrectified or give
  // no scale. A failure of the thesis's chain is not an error: see thesis_status. Stage
  // times go to `times` (may be null) under "colour", "silhouette_scale",
  // "curve_features", "matching" and "scale". `prep`: the pair's PreparePair() (once
  // per pair when several classes are measured); nullopt: prepared here.
  // `scene_rectified`: asked only when the two masks do not line up row for row; when
  // it answers true (the caller found the whole scene rectified), the masks are
  // measured as they are (SilhouetteScale::Measure's known_rectified) instead of
  // refusing the pair. Empty: refused.
  Result<StereoMeasurement> Measure(const StereoPair& pair, const ColourDescriptor& colour,
                                    StageTimes* times = nullptr,
                                    std::optional<StereoPairPrep> prep = std::nullopt,
                                    const std::function<bool()>& scene_rectified = {}) const;

  // The pair's shared inputs (see StereoPairPrep), for Measure() and the searches below.
  // REQUIRES: a valid pair (ValidateStereoPair).
  StereoPairPrep PreparePair(const StereoPair& pair) const;

  // The up to `max_regions` regions of `colour` in the left image, best first
  // (ColourSegmenter::SegmentRegions; Measure() measures the first). Errors as
  // SegmentRegions()'s, prefixed "left image".
  Result<std::vector<ColourSegmentation>> FindInLeft(const StereoPair& pair,
                                                     const ColourDescriptor& colour,
                                                     int max_regions, const StereoPairPrep& prep,
                                                     StageTimes* times = nullptr) const;

  // The region of `colour` that recognition would find of the object `left_mask` marks
  // (CV_8UC1 over the left image, nonzero on it): of the few best regions of the colours
  // within the mark's box, the one that covers most of the mark, cut to the mark and to
  // its largest connected part, described as FindInLeft() describes a region. For
  // registration: parts of an object apart from that region are marked but never found.
  // Errors: InvalidArgument for a bad pair, Params or mask; NotFound ("left image: ...")
  // when no region of the colours lies in the mark.
  Result<ColourSegmentation> FindInMark(const StereoPair& pair, const ColourDescriptor& colour,
                                        const cv::Mat& left_mask, const StereoPairPrep& prep) const;

  // A region `left` of the left image (one of FindInLeft()'s, or any region as the
  // segmenter describes it) measured as Measure() measures its best one: the right view
  // segmented in its band, then the scales. Errors as Measure()'s, and InvalidArgument
  // for a mask that is empty or not of the left image's size.
  Result<StereoMeasurement> MeasureRegion(const StereoPair& pair, const ColourDescriptor& colour,
                                          ColourSegmentation left, StageTimes* times,
                                          const StereoPairPrep& prep,
                                          const std::function<bool()>& scene_rectified = {}) const;

  // The object a user marked with `left_mask` (CV_8UC1 over the left image, nonzero on
  // it): the mask is the left segmentation, its match along the rows of the right image
  // (MatchMarkedObject) the right one, and from them the silhouette scale and the
  // thesis's chain as in Measure(); no colour segmentation. The segmentations' `found`
  // is `colour` and their colour_similarity 1. Errors as Measure()'s, and
  // FailedPrecondition ("right image: ...") when the marked object is not found in the
  // right image.
  Result<StereoMeasurement> MeasureMarked(const StereoPair& pair, const ColourDescriptor& colour,
                                          const cv::Mat& left_mask,
                                          StageTimes* times = nullptr) const;

  // The found colours and colour similarity of `m`'s two masks under `colour`
  // (ColourSegmenter::Describe, with the pair's noise), for masks found otherwise than by
  // the colours: MeasureMarked's, or a region cut by depth. Errors as Describe()'s.
  Status DescribeColours(const StereoPair& pair, const ColourDescriptor& colour,
                         const StereoPairPrep& prep, StereoMeasurement* m) const;

  const Params& params() const { return params_; }

 private:
  // The up to `max_regions` best regions of `colour` within `region` of `image`
  // (clipped), in whole-image coordinates, with the whole image's smallest-object size.
  Result<std::vector<ColourSegmentation>> SegmentIn(const cv::Mat& image, const cv::Rect& region,
                                                    const ColourDescriptor& colour, int max_regions,
                                                    double noise_sigma) const;
  // MeasureRegion() after its checks (Measure()'s best region too).
  Result<StereoMeasurement> MeasureLeftRegion(const StereoPair& pair,
                                              const ColourDescriptor& colour,
                                              ColourSegmentation left, StageTimes* times,
                                              const StereoPairPrep& prep,
                                              const std::function<bool()>& scene_rectified) const;
  // From the two segmentations of `m`: the silhouette scale (its error is returned) and
  // the thesis's chain (its outcome in m->thesis_status).
  Status MeasureScales(const StereoCalibration& calibration,
                       const std::function<bool()>& scene_rectified, StereoMeasurement* m,
                       StageTimes* times) const;
  // The thesis's curve features, matches and D into `m` (segmented already).
  Status MeasureThesisScale(const StereoCalibration& calibration, StereoMeasurement* m,
                            StageTimes* times) const;

  Params params_;
  ColourSegmenter segmenter_;
  CurveFeatureDetector curves_;
  StereoMatcher matcher_;
  ObjectScale scale_;
  SilhouetteScale silhouette_;
};

}  // namespace silhouette
