#include "silhouette/stereo/recognise/stereo_measurer.h"

#include <string>
#include <utility>

namespace silhouette {
namespace {

std::string SizeText(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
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
  return scale.Validate();
}

StereoMeasurer::StereoMeasurer(const Params& params)
    : params_(params),
      segmenter_(params.segmenter),
      curves_(params.curves),
      matcher_(params.matcher),
      scale_(params.scale) {}

Result<StereoMeasurement> StereoMeasurer::Measure(const StereoPair& pair,
                                                  const ColourDescriptor& colour,
                                                  StageTimes* times) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  SILHOUETTE_RETURN_IF_ERROR(ValidateStereoPair(pair));
  StereoMeasurement m;
  {
    // Sec. 3.1: the stored colours separate the object from the background, in each view.
    ScopedStageTimer timer(times, "colour");
    Result<ColourSegmentation> left = segmenter_.Segment(pair.left, colour);
    if (!left.ok()) return left.status().WithPrefix("left image");
    Result<ColourSegmentation> right = segmenter_.Segment(pair.right, colour);
    if (!right.ok()) return right.status().WithPrefix("right image");
    m.left = std::move(*left);
    m.right = std::move(*right);
  }
  {
    ScopedStageTimer timer(times, "curve_features");  // sec. 3.2
    Result<std::vector<CurveFeature>> left = curves_.Detect(m.left.boundary);
    if (!left.ok()) return left.status().WithPrefix("left curve features");
    Result<std::vector<CurveFeature>> right = curves_.Detect(m.right.boundary);
    if (!right.ok()) return right.status().WithPrefix("right curve features");
    m.left_features = std::move(*left);
    m.right_features = std::move(*right);
  }
  {
    ScopedStageTimer timer(times, "matching");  // sec. 3.2.3
    Result<std::vector<StereoMatch>> matches =
        matcher_.Match(m.left_features, m.right_features, pair.calibration);
    if (!matches.ok()) return matches.status().WithPrefix("stereo matching");
    m.matches = std::move(*matches);
  }
  {
    ScopedStageTimer timer(times, "scale");  // sec. 3.3
    Result<ObjectScaleMeasurement> scale = scale_.Measure(m.matches);
    if (!scale.ok()) return scale.status().WithPrefix("3D scale");
    m.scale = *scale;
  }
  return m;
}

}  // namespace silhouette
