#include "silhouette/detect/detector.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "silhouette/classify/combination.h"
#include "silhouette/core/stage_timer.h"

namespace silhouette {

Status Detector::Params::Validate() const {
  SILHOUETTE_RETURN_IF_ERROR(segment.Validate());
  return descriptors.Validate();
}

Status Detector::Options::Validate() const {
  if (views.empty()) return Status::InvalidArgument("views: at least one view is needed");
  for (size_t i = 0; i < views.size(); ++i) {
    if (!views[i].matrix().allFinite()) {
      return Status::InvalidArgument("views[" + std::to_string(i) + "]: not finite");
    }
  }
  if (!std::isfinite(min_margin)) return Status::InvalidArgument("min_margin: must be finite");
  return Status::Ok();
}

Detector::Detector(const Params& params)
    : valid_(params.Validate()), segmenter_(params.segment), descriptors_(params.descriptors) {}

Result<Recognition> Detector::Run(const Scan& scan,
                                  const std::vector<std::shared_ptr<const ClassModel>>& models,
                                  const Options& options, const CancelCheck& cancel) const {
  SILHOUETTE_RETURN_IF_ERROR(valid_);
  SILHOUETTE_RETURN_IF_ERROR(options.Validate());
  auto check = [&]() { return cancel ? cancel() : Status::Ok(); };

  // Which raw features are needed at all: computed once per contour, shared by classes.
  std::set<DescriptorKind> needed;
  for (const auto& model : models) {
    for (const DescriptorModel* d : UsedDescriptors(*model, options.descriptors_to_use)) {
      needed.insert(d->kind);
    }
  }

  Recognition out;
  SILHOUETTE_ASSIGN_OR_RETURN(LabelGrid labels, segmenter_.Label(scan, &out.times));
  for (size_t v = 0; v < options.views.size(); ++v) {
    SILHOUETTE_RETURN_IF_ERROR(check());
    SILHOUETTE_ASSIGN_OR_RETURN(ViewSegmentation view,
                                segmenter_.SegmentView(scan, labels, options.views[v], &out.times));
    SILHOUETTE_RETURN_IF_ERROR(check());
    out.contours_considered += static_cast<int>(view.contours.size());
    for (size_t c = 0; c < view.contours.size() && !needed.empty(); ++c) {
      const Contour& contour = view.contours[c];
      ContourFeatures raw;
      {
        ScopedStageTimer timer(&out.times, kStageFeatures);
        const std::vector<cv::Point2f> points = ToFloatPoints(contour);
        for (DescriptorKind kind : needed) {
          Result<FeatureVector> f = descriptors_.Compute(kind, points);
          // A degenerate contour has no feature: it cannot be any class.
          if (f.ok()) raw.emplace(kind, std::move(f).value());
        }
      }
      ScopedStageTimer timer(&out.times, kStageClassification);
      const std::optional<ClassDecision> decision =
          BestClass(models, options.descriptors_to_use, raw, options.min_margin);
      if (!decision) continue;
      const ClassModel* best = decision->model;
      Detection d;
      d.class_name = best->class_name;
      d.class_id = best->class_id;
      d.model_version = best->version;
      d.score = decision->vote.score;
      d.threshold = decision->vote.threshold;
      d.view_index = static_cast<int>(v);
      d.contour_index = static_cast<int>(c);
      d.contour = contour;
      MeasureDetection(scan, view.image, d);
      out.detections.push_back(std::move(d));
    }
    out.views.push_back(std::move(view));
  }
  std::stable_sort(out.detections.begin(), out.detections.end(),
                   [](const Detection& a, const Detection& b) {
                     return a.score - a.threshold > b.score - b.threshold;
                   });
  return out;
}

void MeasureDetection(const Scan& scan, const RangeImage& image, Detection& detection) {
  const cv::Mat1b mask = ContourMask(detection.contour, image.point_index.size());
  std::vector<uint8_t> seen(static_cast<size_t>(scan.size()), 0);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  int n = 0;
  const cv::Rect box = detection.contour.bbox & cv::Rect(0, 0, mask.cols, mask.rows);
  for (int y = box.y; y < box.y + box.height; ++y) {
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (mask(y, x) == 0) continue;
      const int index = image.point_index(y, x);
      if (index < 0 || index >= scan.size() || seen[index] || !scan.IsValid(index)) continue;
      seen[index] = 1;
      const Eigen::Vector3d p = scan.points[index].cast<double>();
      sum += p;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      ++n;
    }
  }
  detection.num_points = n;
  if (n == 0) return;
  detection.centroid_m = sum / n;
  detection.extent_m = hi - lo;
}

}  // namespace silhouette
