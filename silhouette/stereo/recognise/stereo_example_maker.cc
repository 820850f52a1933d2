#include "silhouette/stereo/recognise/stereo_example_maker.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>

#include "silhouette/stereo/colour/colour_image.h"
#include "silhouette/stereo/colour/colour_segmenter.h"

namespace silhouette {

Status StereoExampleMaker::Params::Validate() const {
  SILHOUETTE_RETURN_IF_ERROR(clusterer.Validate());
  return measurer.Validate();
}

StereoExampleMaker::StereoExampleMaker(const Params& params)
    : params_(params), clusterer_(params.clusterer), measurer_(params.measurer) {}

Result<cv::Mat> StereoExampleMaker::MaskOfBox(const cv::Mat& left, const cv::Rect& box) {
  SILHOUETTE_RETURN_IF_ERROR(internal::CheckBgrImage(left, "bbox image"));
  const cv::Rect image(cv::Point(0, 0), left.size());
  if (box.width <= 0 || box.height <= 0) {
    return Status::InvalidArgument("bbox: empty (" + std::to_string(box.width) + "x" +
                                   std::to_string(box.height) + ")");
  }
  if ((box & image) != box) {
    return Status::InvalidArgument("bbox: leaves the " + std::to_string(left.cols) + "x" +
                                   std::to_string(left.rows) + " image");
  }
  // GrabCut on the box and a margin of half its size (at least 16 px) around it: the
  // background's colours are learnt there, not from the whole room.
  const int mx = std::max(16, box.width / 2), my = std::max(16, box.height / 2);
  const cv::Rect roi =
      cv::Rect(box.x - mx, box.y - my, box.width + 2 * mx, box.height + 2 * my) & image;
  if (roi.area() - box.area() < box.area() / 10) {
    return Status::InvalidArgument(
        "bbox: covers (nearly) the whole image, leaving no background to tell the object "
        "from; give a smaller box or a mask");
  }
  // Ours, not tuned: 5 iterations.
  constexpr int kGrabCutIterations = 5;
  cv::Mat labels(roi.size(), CV_8UC1, cv::Scalar(cv::GC_BGD));
  cv::Mat bgd_model, fgd_model;
  try {
    cv::grabCut(left(roi), labels, box - roi.tl(), bgd_model, fgd_model, kGrabCutIterations,
                cv::GC_INIT_WITH_RECT);
  } catch (const cv::Exception& e) {
    return Status::FailedPrecondition(std::string("bbox: GrabCut failed: ") + e.what());
  }
  const cv::Mat object = (labels == cv::GC_FGD) | (labels == cv::GC_PR_FGD);
  // The largest connected region: specks of a look-alike background are not the object.
  const cv::Mat largest = LargestConnectedRegion(object);
  if (cv::countNonZero(largest) == 0) {
    return Status::FailedPrecondition(
        "bbox: GrabCut found no object in the box (its colours match the surroundings); give "
        "a mask");
  }
  cv::Mat mask = cv::Mat::zeros(left.size(), CV_8UC1);
  largest.copyTo(mask(roi));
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
  if (!object_mask.empty()) {
    // The object as recognition will find it, measured as marked (see
    // region_silhouette_scale_m). Nothing of it found: the mark's scale stands alone.
    Result<ColourSegmentation> region =
        measurer_.FindInMark(pair, example.colour, object_mask, measurer_.PreparePair(pair));
    if (region.ok()) {
      Result<StereoMeasurement> found = measurer_.MeasureMarked(pair, example.colour, region->mask);
      if (found.ok()) example.region_silhouette_scale_m = found->silhouette.scale_m;
    }
  }
  return example;
}

}  // namespace silhouette
