// The contour descriptors of Stiene 2006 sec. 5 (Table 1). The enum values are stored
// in the model store and sent over the wire: never renumber.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace silhouette {

enum class DescriptorKind : int {
  kEigenCss = 1,
  // Reserved for the descriptors of the next stage of work (issue 3):
  // kGeometricHu = 2, kZernike = 3, kArt = 4, kOrthogonalArt = 5, kBorderSignature = 6,
};

using FeatureVector = Eigen::VectorXd;

// "eigen_css"
std::string_view DescriptorName(DescriptorKind kind);
// nullopt for an unknown name.
std::optional<DescriptorKind> DescriptorFromName(std::string_view name);
// Every descriptor the library implements.
std::vector<DescriptorKind> AllDescriptors();

}  // namespace silhouette
