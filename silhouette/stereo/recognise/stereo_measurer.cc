#include "silhouette/stereo/recognise/stereo_measurer.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>

#include "silhouette/stereo/colour/image_noise.h"

namespace silhouette {
namespace {

std::string SizeText(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

// The segmentation that `mask` (CV_8UC1, 255 inside) is, of colours `found`.
ColourSegmentation SegmentationOf(cv::Mat mask, ColourDescriptor found, double similarity) {
  ColourSegmentation s;
  s.mask = std::move(mask);
  s.box = cv::boundingRect(s.mask);
  s.boundary = LargestOuterBoundary(s.mask);
  s.colour_similarity = similarity;
  s.found = std::move(found);
  return s;
}

}  // namespace

Status ValidateStereoPair(const StereoPair& pair) {
  auto check = [](const char* name, const cv::Mat& image) {
    if (image.empty()) return Status::InvalidArgument(std::string(name) + ": empty image");
    if (image.type() != CV_8UC3) {
      return Status::InvalidArgument(std::string(name) + ": image must be 8-bit BGR");
    }
    return Status::Ok();
  };
  SILHOUETTE_RETURN_IF_ERROR(check("left", pair.left));
  SILHOUETTE_RETURN_IF_ERROR(check("right", pair.right));
  if (pair.left.size() != pair.right.size()) {
    return Status::InvalidArgument("right: " + SizeText(pair.right) + ", left is " +
                                   SizeText(pair.left) + " (a rectified pair has one size)");
  }
  SILHOUETTE_RETURN_IF_ERROR(pair.calibration.Validate());
  return pair.calibration.CheckImageSize(pair.left.size());
}

Status StereoMeasurer::Params::Validate() const {
  SILHOUETTE_RETURN_IF_ERROR(segmenter.Validate());
  SILHOUETTE_RETURN_IF_ERROR(curves.Validate());
  SILHOUETTE_RETURN_IF_ERROR(matcher.Validate());
  SILHOUETTE_RETURN_IF_ERROR(silhouette.Validate());
  if (Status st = marked.Validate(); !st.ok()) {
    return Status(st.code(), "marked." + st.message());
  }
  return scale.Validate();
}

StereoMeasurer::StereoMeasurer(const Params& params)
    : params_(params),
      segmenter_(params.segmenter),
      curves_(params.curves),
      matcher_(params.matcher),
      scale_(params.scale),
      silhouette_(params.silhouette) {}

StereoPairPrep StereoMeasurer::PreparePair(const StereoPair& pair) const {
  // Below 8 x 8 there is no estimate: the segmenter's largest tolerance (negative).
  const Result<double> left = EstimateImageNoise(pair.left);
  const Result<double> right = EstimateImageNoise(pair.right);
  return StereoPairPrep{left.ok() ? *left : -1, right.ok() ? *right : -1,
                        segmenter_.Smoothed(pair.left)};
}

Result<std::vector<ColourSegmentation>> StereoMeasurer::SegmentIn(const cv::Mat& image,
                                                                  const cv::Rect& region,
                                                                  const ColourDescriptor& colour,
                                                                  int max_regions,
                                                                  double noise_sigma) const {
  const cv::Rect whole(0, 0, image.cols, image.rows);
  const cv::Rect r = region & whole;
  if (r == whole) return segmenter_.SegmentRegions(image, colour, max_regions, noise_sigma);
  if (r.area() == 0) return Status::NotFound("the region to search is outside the image");
  ColourSegmenter::Params p = params_.segmenter;
  // The same smallest object, in pixels, as on the whole image.
  p.min_object_fraction =
      std::min(0.999, p.min_object_fraction * static_cast<double>(image.total()) / r.area());
  SILHOUETTE_ASSIGN_OR_RETURN(
      std::vector<ColourSegmentation> found,
      ColourSegmenter(p, segmenter_.palette())
          .SegmentRegions(image(r).clone(), colour, max_regions, noise_sigma));
  // Back to whole-image coordinates.
  for (ColourSegmentation& s : found) {
    cv::Mat mask = cv::Mat::zeros(image.size(), CV_8UC1);
    s.mask.copyTo(mask(r));
    s.mask = mask;
    s.box += r.tl();
    for (cv::Point& q : s.boundary) q += r.tl();
  }
  return found;
}

Status StereoMeasurer::MeasureThesisScale(const StereoCalibration& calibration,
                                          StereoMeasurement* m, StageTimes* times) const {
  {
    ScopedStageTimer timer(times, "curve_features");  // sec. 3.2
    Result<std::vector<CurveFeature>> left = curves_.Detect(m->left.boundary);
    if (!left.ok()) return left.status().WithPrefix("left curve features");
    Result<std::vector<CurveFeature>> right = curves_.Detect(m->right.boundary);
    if (!right.ok()) return right.status().WithPrefix("right curve features");
    m->left_features = std::move(*left);
    m->right_features = std::move(*right);
  }
  {
    ScopedStageTimer timer(times, "matching");  // sec. 3.2.3
    Result<std::vector<StereoMatch>> matches =
        matcher_.Match(m->left_features, m->right_features, calibration);
    if (!matches.ok()) return matches.status().WithPrefix("stereo matching");
    m->matches = std::move(*matches);
  }
  ScopedStageTimer timer(times, "scale");  // sec. 3.3
  Result<ObjectScaleMeasurement> scale = scale_.Measure(m->matches);
  if (!scale.ok()) return scale.status().WithPrefix("3D scale");
  m->scale = *scale;
  return Status::Ok();
}

Status StereoMeasurer::MeasureScales(const StereoCalibration& calibration,
                                     const std::function<bool()>& scene_rectified,
                                     StereoMeasurement* m, StageTimes* times) const {
  {
    ScopedStageTimer timer(times, "silhouette_scale");  // ours
    Result<SilhouetteScaleMeasurement> silhouette =
        silhouette_.Measure(m->left.mask, m->right.mask, calibration);
    if (IsUnrectifiedRefusal(silhouette.status()) && scene_rectified && scene_rectified()) {
      silhouette = silhouette_.Measure(m->left.mask, m->right.mask, calibration,
                                       /*known_rectified=*/true);
    }
    if (!silhouette.ok()) return silhouette.status().WithPrefix("silhouette scale");
    m->silhouette = *silhouette;
  }
  m->thesis_status = MeasureThesisScale(calibration, m, times);
  return Status::Ok();
}

Result<StereoMeasurement> StereoMeasurer::Measure(
    const StereoPair& pair, const ColourDescriptor& colour, StageTimes* times,
    std::optional<StereoPairPrep> prep, const std::function<bool()>& scene_rectified) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  SILHOUETTE_RETURN_IF_ERROR(ValidateStereoPair(pair));
  if (!prep) {
    ScopedStageTimer timer(times, "colour");
    prep = PreparePair(pair);
  }
  SILHOUETTE_ASSIGN_OR_RETURN(std::vector<ColourSegmentation> left,
                              FindInLeft(pair, colour, 1, *prep, times));
  return MeasureLeftRegion(pair, colour, std::move(left.front()), times, *prep, scene_rectified);
}

Result<std::vector<ColourSegmentation>> StereoMeasurer::FindInLeft(const StereoPair& pair,
                                                                   const ColourDescriptor& colour,
                                                                   int max_regions,
                                                                   const StereoPairPrep& prep,
                                                                   StageTimes* times) const {
  // Sec. 3.1: the stored colours separate the object from the background, in each view.
  ScopedStageTimer timer(times, "colour");
  Result<std::vector<ColourSegmentation>> regions =
      prep.left_smoothed.empty()
          ? segmenter_.SegmentRegions(pair.left, colour, max_regions, prep.left_sigma)
          : segmenter_.SegmentRegions(pair.left, prep.left_smoothed, colour, max_regions,
                                      prep.left_sigma);
  if (!regions.ok()) return regions.status().WithPrefix("left image");
  return regions;
}

Result<ColourSegmentation> StereoMeasurer::FindInMark(const StereoPair& pair,
                                                      const ColourDescriptor& colour,
                                                      const cv::Mat& left_mask,
                                                      const StereoPairPrep& prep) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  SILHOUETTE_RETURN_IF_ERROR(ValidateStereoPair(pair));
  if (left_mask.type() != CV_8UC1 || left_mask.size() != pair.left.size()) {
    return Status::InvalidArgument("mask: need CV_8UC1 of the left image's size");
  }
  const cv::Mat mark = left_mask != 0;
  const cv::Rect box = cv::boundingRect(mark);
  if (box.area() == 0) return Status::InvalidArgument("mask: empty");
  // Ours: the body and up to three parts or background patches of the colours in the box.
  constexpr int kRegionsInMark = 4;
  Result<std::vector<ColourSegmentation>> regions =
      SegmentIn(pair.left, box, colour, kRegionsInMark, prep.left_sigma);
  if (!regions.ok()) return regions.status().WithPrefix("left image");
  cv::Mat best;
  int best_inside = 0;
  for (const ColourSegmentation& r : *regions) {
    cv::Mat inside = r.mask & mark;
    const int n = cv::countNonZero(inside);
    if (n > best_inside) best_inside = n, best = std::move(inside);
  }
  if (best_inside == 0) {
    return Status::NotFound("left image: no region of the colours lies in the mask");
  }
  // The mark can split a region that left it (a wall patch joining the object).
  Result<ColourSegmentation> described =
      segmenter_.Describe(pair.left, LargestConnectedRegion(best), colour, prep.left_sigma);
  if (!described.ok()) return described.status().WithPrefix("left image");
  return described;
}

Result<StereoMeasurement> StereoMeasurer::MeasureRegion(
    const StereoPair& pair, const ColourDescriptor& colour, ColourSegmentation left,
    StageTimes* times, const StereoPairPrep& prep,
    const std::function<bool()>& scene_rectified) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  SILHOUETTE_RETURN_IF_ERROR(ValidateStereoPair(pair));
  if (left.mask.type() != CV_8UC1 || left.mask.size() != pair.left.size() || left.box.area() == 0) {
    return Status::InvalidArgument(
        "left region: need a non-empty CV_8UC1 mask of the left image's size");
  }
  return MeasureLeftRegion(pair, colour, std::move(left), times, prep, scene_rectified);
}

Result<StereoMeasurement> StereoMeasurer::MeasureLeftRegion(
    const StereoPair& pair, const ColourDescriptor& colour, ColourSegmentation left,
    StageTimes* times, const StereoPairPrep& prep,
    const std::function<bool()>& scene_rectified) const {
  StereoMeasurement m;
  {
    ScopedStageTimer timer(times, "colour");
    // Rectified: the object lies on the same rows, at most max_disparity_px to the left.
    const int margin = static_cast<int>(std::ceil(params_.matcher.row_tolerance_px)) + 8;
    const cv::Rect& b = left.box;
    const int x0 = b.x - static_cast<int>(std::ceil(params_.matcher.max_disparity_px)) - margin;
    const cv::Rect band(x0, b.y - margin, b.x + b.width + margin - x0, b.height + 2 * margin);
    Result<std::vector<ColourSegmentation>> right =
        SegmentIn(pair.right, band, colour, 1, prep.right_sigma);
    if (!right.ok()) return right.status().WithPrefix("right image");
    m.left = std::move(left);
    m.right = std::move(right->front());
  }
  SILHOUETTE_RETURN_IF_ERROR(MeasureScales(pair.calibration, scene_rectified, &m, times));
  return m;
}

Result<StereoMeasurement> StereoMeasurer::MeasureMarked(const StereoPair& pair,
                                                        const ColourDescriptor& colour,
                                                        const cv::Mat& left_mask,
                                                        StageTimes* times) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  SILHOUETTE_RETURN_IF_ERROR(ValidateStereoPair(pair));
  StereoMeasurement m;
  {
    ScopedStageTimer timer(times, "colour");
    Result<MarkedObjectMatch> match =
        MatchMarkedObject(pair.left, pair.right, left_mask, params_.marked);
    if (!match.ok()) return match.status();
    m.left = SegmentationOf(cv::Mat(left_mask != 0), colour, 1.0);
    m.right = SegmentationOf(std::move(match->right_mask), colour, 1.0);
  }
  SILHOUETTE_RETURN_IF_ERROR(MeasureScales(pair.calibration, {}, &m, times));
  return m;
}

Status StereoMeasurer::DescribeColours(const StereoPair& pair, const ColourDescriptor& colour,
                                       const StereoPairPrep& prep, StereoMeasurement* m) const {
  SILHOUETTE_ASSIGN_OR_RETURN(
      const ColourSegmentation left,
      segmenter_.Describe(pair.left, m->left.mask, colour, prep.left_sigma));
  SILHOUETTE_ASSIGN_OR_RETURN(
      const ColourSegmentation right,
      segmenter_.Describe(pair.right, m->right.mask, colour, prep.right_sigma));
  m->left.found = left.found;
  m->left.colour_similarity = left.colour_similarity;
  m->right.found = right.found;
  m->right.colour_similarity = right.colour_similarity;
  return Status::Ok();
}

}  // namespace silhouette
