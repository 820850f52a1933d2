#include "silhouette/descriptors/contour_descriptors.h"

#include <string>

namespace silhouette {

Status ContourDescriptors::Params::Validate() const { return eigen_css.Validate(); }

ContourDescriptors::ContourDescriptors(const Params& params)
    : params_(params), eigen_css_(params.eigen_css) {}

Result<FeatureVector> ContourDescriptors::Compute(DescriptorKind kind,
                                                  const std::vector<cv::Point2f>& contour) const {
  switch (kind) {
    case DescriptorKind::kEigenCss: {
      Result<FeatureVector> x = eigen_css_.Compute(contour);
      if (!x.ok()) return x.status().WithPrefix("eigen_css");
      return x;
    }
  }
  return Status::Unimplemented("descriptor kind " + std::to_string(static_cast<int>(kind)) +
                               ": not in this build");
}

}  // namespace silhouette
