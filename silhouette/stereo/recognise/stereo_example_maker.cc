#include "silhouette/stereo/recognise/stereo_example_maker.h"

#include <string>
#include <utility>

namespace silhouette {

Status StereoExampleMaker::Params::Validate() const {
  SILHOUETTE_RETURN_IF_ERROR(clusterer.Validate());
  return measurer.Validate();
}

StereoExampleMaker::StereoExampleMaker(const Params& params)
    : params_(params), clusterer_(params.clusterer), measurer_(params.measurer) {}

Result<cv::Mat> StereoExampleMaker::MaskOfBox(const cv::Size& image_size, const cv::Rect& box) {
  if (box.width <= 0 || box.height <= 0) {
    return Status::InvalidArgument("bbox: empty (" + std::to_string(box.width) + "x" +
                                   std::to_string(box.height) + ")");
  }
  if ((box & cv::Rect(cv::Point(0, 0), image_size)) != box) {
    return Status::InvalidArgument("bbox: leaves the " + std::to_string(image_size.width) + "x" +
                                   std::to_string(image_size.height) + " image");
  }
  cv::Mat mask = cv::Mat::zeros(image_size, CV_8UC1);
  mask(box).setTo(255);
  return mask;
}

Result<StereoExample> StereoExampleMaker::Make(const StereoPair& pair,
                                               const cv::Mat& object_mask) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  SILHOUETTE_RETURN_IF_ERROR(ValidateStereoPair(pair));
  Result<ColourClustering> clustering = clusterer_.Cluster(pair.left, object_mask);
  if (!clustering.ok()) return clustering.status().WithPrefix("colour clustering");
  // A marked object is measured from its mask (and the mask's match in the right
  // image); without one, from the colours as at recognition.
  Result<StereoMeasurement> m =
      object_mask.empty() ? measurer_.Measure(pair, clustering->descriptor)
                          : measurer_.MeasureMarked(pair, clustering->descriptor, object_mask);
  if (!m.ok()) return m.status();
  StereoExample example;
  example.colour = std::move(clustering->descriptor);
  example.scale_m = m->thesis_status.ok() ? m->scale.scale_m : 0;
  example.matches = m->thesis_status.ok() ? static_cast<int>(m->matches.size()) : 0;
  example.silhouette_scale_m = m->silhouette.scale_m;
  example.boundary = std::move(m->left.boundary);
  return example;
}

}  // namespace silhouette
