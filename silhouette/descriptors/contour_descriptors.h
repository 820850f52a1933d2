// Computes any descriptor of DescriptorKind for a contour: the one entry point the
// detector, the trainer and the tools use, so every caller gets the same Params.
// Immutable: thread-safe.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "silhouette/core/result.h"
#include "silhouette/descriptors/descriptor_kind.h"
#include "silhouette/descriptors/eigen_css.h"

namespace silhouette {

class ContourDescriptors {
 public:
  struct Params {
    EigenCssDescriptor::Params eigen_css;
    Status Validate() const;
  };

  explicit ContourDescriptors(const Params& params);

  // The raw feature (before any per-class eigenspace). InvalidArgument for degenerate
  // contours; Unimplemented for a kind this build does not have.
  Result<FeatureVector> Compute(DescriptorKind kind, const std::vector<cv::Point2f>& contour) const;

 private:
  Params params_;
  EigenCssDescriptor eigen_css_;
};

}  // namespace silhouette
