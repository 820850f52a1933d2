// Chains the stages of the range pipeline: segmentation per view, descriptors per
// contour, each class's SVMs, and the 3D position of each detection.
// Immutable: Run() is thread-safe (models are shared read-only).
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <vector>

#include "silhouette/classify/class_model.h"
#include "silhouette/core/result.h"
#include "silhouette/descriptors/contour_descriptors.h"
#include "silhouette/detect/detection.h"
#include "silhouette/detect/segmenter.h"

namespace silhouette {

class Detector {
 public:
  struct Params {
    Segmenter::Params segment;
    ContourDescriptors::Params descriptors;
    // Views to render (paper: testing uses one, the scanner's own).
    std::vector<Eigen::Isometry3d> views = {Eigen::Isometry3d::Identity()};
    // Reported when score - threshold >= min_margin.
    double min_margin = 0.0;
    // Descriptors to use; empty = every descriptor the class has a model for.
    std::vector<DescriptorKind> descriptors_to_use;
    Status Validate() const;
  };

  // Polled between stages; returning a non-OK Status (CANCELLED, DEADLINE_EXCEEDED)
  // stops the run with that status.
  using CancelCheck = std::function<Status()>;

  // InvalidArgument for a bad scan or params; FailedPrecondition when no point is left
  // after floor removal. An empty `models` list gives contours but no detections.
  static Result<Recognition> Run(const Scan& scan,
                                 const std::vector<std::shared_ptr<const ClassModel>>& models,
                                 const Params& params, const CancelCheck& cancel = {});
};

// Centroid, extent and count of the valid scan points behind `contour` in `image`.
void MeasureDetection(const Scan& scan, const RangeImage& image, Detection& detection);

}  // namespace silhouette
