// The test side of the thesis's colour feature (Byeon 2010 sec. 3.1, Fig. 4.4): a stored
// ColourDescriptor separates its object from the background of a test image. Pixels
// whose colour matches one of the descriptor's regions are kept, connected regions
// below a size are removed, and the object is the connected region of matching pixels
// (either colour, 8-connected, so a two-colour object's second colour comes with its
// adjacent part) with the most pixels, weighted by how well its shares of the two
// colours agree with the descriptor's area fractions (ours).
//
// The match rule (Params::rule):
// - kShadedMean (default, ours): a pixel x matches region mean m when it lies within
//   `colour_tolerance` of the segment { k m : gain_min <= k <= gain_max }, i.e.
//   |x - k* m| <= tol s with k* = clamp(x.m / m.m, gain_min, gain_max) and s =
//   clamp(k*, tolerance_floor, 1). A diffuse (non-
//   textured, Lambertian) surface under brighter or dimmer light scales its colour by
//   one factor, so the segment holds the object's colour under every illumination in
//   the range and the tolerance takes noise, JPEG and clipped channels. For a black
//   mean (|m| < 1) it is the ball of radius tol around m.
// - kPaletteIndex (the thesis's literal reading): x matches when its nearest model
//   colour is the region's palette_index. Kept to measure against: a 30 % dimmer red
//   (200, 30, 30) -> (140, 21, 21) moves from red to maroon, and the object is lost.
//
// Colour similarity (for ranking, [0, 1], 1 = same colours): for every descriptor
// region r with fraction f_r, the mean c_r of the found object's pixels matched to r
// against the stored mean m_r, illumination factored out as in the match rule:
// s_r = exp(-|c_r - k* m_r|^2 / (2 sigma^2)), k* from c_r; similarity = sum f_r s_r, a
// region with no pixel in the object counting 0.
// Cost at 640x480 on one core of a 2.1 GHz AMD EPYC (bench/stereo_colour_bench.cc):
// 1.5 ms for a bottle in a drawn cluttered scene, 2.3 ms on a photograph at the largest
// tolerance, where 85 % of the image matches.
// Immutable after construction: Segment() is thread-safe.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "silhouette/core/result.h"
#include "silhouette/stereo/colour/model_palette.h"
#include "silhouette/stereo/stereo_types.h"

namespace silhouette {

struct ColourSegmentation {
  cv::Mat mask;                     // CV_8UC1, 255 on the object
  cv::Rect box;                     // the mask's bounding box
  std::vector<cv::Point> boundary;  // outer boundary, every pixel (findContours order)
  double colour_similarity = 0;     // [0, 1], see above
  // Per stored region, same order: the mean colour of the object's pixels matched to
  // it, its share of the object's pixels, and the mean's nearest model colour (-1 and
  // 0 when no pixel of the object matched it).
  ColourDescriptor found;
};

// The outer boundary of the largest region of `mask` (CV_8UC1, nonzero inside), every
// pixel in findContours order; empty for an empty mask.
std::vector<cv::Point> LargestOuterBoundary(const cv::Mat& mask);

// The largest 8-connected region of `mask` (CV_8UC1, nonzero inside), 255 on it, 0 elsewhere
// (the first of equal ones in scan order); all 0 for an empty mask.
cv::Mat LargestConnectedRegion(const cv::Mat& mask);

class ColourSegmenter {
 public:
  enum class MatchRule { kShadedMean = 0, kPaletteIndex = 1 };

  struct Params {
    MatchRule rule = MatchRule::kShadedMean;
    // The illumination range the kShadedMean segment spans, as factors of the trained
    // colour. Ours: the thesis's illumination condition runs 100-300 lux (sec. 4.1), so
    // a class trained at 300 lux is seen at down to 1/3 of its colour (0.3 leaves room
    // for the shading across a curved face), and one trained at 100 lux at up to 3x;
    // 1.6 covers training at ~200 lux and brighter faces. Wider admits more dark or
    // pale background.
    double gain_min = 0.3;
    double gain_max = 1.6;
    // Distance (RGB units, 0-255 per channel) from the segment still matched at full
    // gain: noise_tolerance_factor times the image's noise sigma (EstimateImageNoise,
    // or the caller's), within [min_colour_tolerance, colour_tolerance]. A non-textured
    // Lambertian object under white light lies on its segment but for the noise, so
    // the tolerance need only take the noise: a fixed 30 (sigma 8's 99.7 %) let dark
    // walls pass for a dark chair and a grey wall for a glass (mean overlap with the
    // true mask 0.32 on the development renders, 0.20 on heldout_dev; 0.79 and 0.51 at
    // 6-7). Ours: 3.5 sigma (after the median, the noise is ~0.6 sigma per channel:
    // 3.5 sigma leaves ~6 of them); 6 at least, for JPEG and rendering steps; 30 at
    // most, a noisy webcam's. noise_tolerance_factor 0: always colour_tolerance.
    double colour_tolerance = 30;
    double noise_tolerance_factor = 3.5;
    double min_colour_tolerance = 6;
    // The tolerance scales with the gain k* below 1, down to this fraction: a surface
    // in a third of the light has a third of the colour differences, and a fixed 30
    // there let a maroon wall pass for a dim red cup. Ours: 1/3 keeps 10 at 100 lux
    // against 300, still ~5 sigma of a good sensor's noise. 1: a fixed tolerance.
    double tolerance_floor = 1.0 / 3;
    // Median aperture before matching, as ColourClusterer::Params::median_blur_px.
    int median_blur_px = 3;
    // Connected regions of matching pixels, and the object, below this share of the
    // image are removed (sec. 3.1.2 step 4 applied to the test image). Ours: 0.1 %
    // (307 px at 640x480) drops background speckle, keeps objects down to ~18x18 px.
    double min_object_fraction = 0.001;
    // Width (RGB units) of the colour similarity's Gaussian at the largest tolerance,
    // scaled with the tolerance the image's noise sets (a region's mean colour is far
    // less noisy than a pixel: at tolerance 6 a look-alike 5 off scored 0.97 with a fixed
    // 20, and every match looked like the object). Ours: at tolerance 30 a residual of
    // 20 (a clear hue shift at mid brightness) scores 0.61, of 40 0.14; at tolerance 6,
    // residuals of 4 and 8.
    double similarity_sigma = 20;

    // OK, or InvalidArgument naming the bad field.
    Status Validate() const;
  };

  explicit ColourSegmenter(const Params& params,
                           const ModelPalette& palette = ModelPalette::Default())
      : params_(params), palette_(palette) {}

  // The object of `descriptor` in `bgr` (CV_8UC3, BGR). InvalidArgument for bad Params,
  // an empty or non-CV_8UC3 image, or a descriptor without 1 or 2 regions, with a
  // non-finite or out-of-range mean or palette index; NotFound (saying how large the
  // best match was) when no connected region of at least min_object_fraction of the
  // image matches the descriptor's first colour.
  // `noise_sigma`: the image's noise (EstimateImageNoise of the whole image, when `bgr`
  // is a crop of it); negative: estimated from `bgr`.
  Result<ColourSegmentation> Segment(const cv::Mat& bgr, const ColourDescriptor& descriptor,
                                     double noise_sigma = -1) const;

  // The up to `max_regions` best regions of `descriptor` in `bgr`, best first by the rule
  // Segment() chooses its object by (the first is Segment()'s), each described as it.
  // The next ones are for a caller that can tell the object apart by more than colour:
  // a room surface or another thing in a shade of the object's colours can be the largest
  // region (ours). Errors as Segment()'s, and InvalidArgument for max_regions < 1.
  Result<std::vector<ColourSegmentation>> SegmentRegions(const cv::Mat& bgr,
                                                         const ColourDescriptor& descriptor,
                                                         int max_regions,
                                                         double noise_sigma = -1) const;

  // SegmentRegions() of `bgr` given its Smoothed() image, for a caller that searches one
  // image for many descriptors: the smoothing is done once. InvalidArgument also when
  // `smoothed` is not of `bgr`'s size and type.
  Result<std::vector<ColourSegmentation>> SegmentRegions(const cv::Mat& bgr,
                                                         const cv::Mat& smoothed,
                                                         const ColourDescriptor& descriptor,
                                                         int max_regions,
                                                         double noise_sigma = -1) const;

  // `bgr` median-smoothed as it is before matching (Params::median_blur_px; `bgr` itself
  // when that is 0 or 1). REQUIRES: valid Params, a CV_8UC3 image.
  cv::Mat Smoothed(const cv::Mat& bgr) const;

  // The region `mask` (CV_8UC1 of the image's size, nonzero inside) described as Segment()
  // describes the object it finds: the mask, its box and outer boundary, the mean colour
  // and share of its pixels that match each of the descriptor's colours, and their colour
  // similarity. For a region found otherwise (a cut by depth), whose colours would
  // otherwise be those of the region it came from. Errors as Segment()'s, and
  // InvalidArgument for a mask of another type or size; an empty mask has similarity 0.
  Result<ColourSegmentation> Describe(const cv::Mat& bgr, const cv::Mat& mask,
                                      const ColourDescriptor& descriptor,
                                      double noise_sigma = -1) const;

  // The colour tolerance at `noise_sigma` (see Params). REQUIRES: valid Params.
  double Tolerance(double noise_sigma) const;

  // The similarity above of two descriptors' region means (regions paired in order;
  // `found` regions with palette_index -1 count 0), its width similarity_sigma scaled by
  // tolerance / colour_tolerance (the match's tolerance; <= 0: unscaled).
  // REQUIRES: valid Params.
  double ColourSimilarity(const ColourDescriptor& stored, const ColourDescriptor& found,
                          double tolerance = -1) const;

  const Params& params() const { return params_; }
  const ModelPalette& palette() const { return palette_; }

 private:
  // Tolerance() of `noise_sigma`, or of the noise estimated from `bgr` when it is negative.
  double ToleranceOf(const cv::Mat& bgr, double noise_sigma) const;

  Params params_;
  ModelPalette palette_;
};

}  // namespace silhouette
