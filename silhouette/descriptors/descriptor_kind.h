// The contour descriptors of Stiene 2006 sec. 5 (Table 1). The enum values are stored
// in the model store and sent over the wire: never renumber.
#pragma once

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace silhouette {

enum class DescriptorKind : int {
  kEigenCss = 1,         // c3, 200-D (eigen_css.h)
  kGeometricHu = 2,      // c1, 13-D (geometric_hu.h)
  kZernike = 3,          // c2, 42-D (zernike.h)
  kArt = 4,              // c5, 35-D (art.h, MPEG-7 radial basis)
  kOrthogonalArt = 5,    // c6, 35-D (art.h, orthonormal radial basis)
  kBorderSignature = 6,  // c4, 32-D (border_signature.h)
};

using FeatureVector = Eigen::VectorXd;
// One contour's features, a descriptor absent when the contour is degenerate for it.
using ContourFeatures = std::map<DescriptorKind, FeatureVector>;

// "geometric_hu", "zernike", "eigen_css", "border_signature", "art", "orthogonal_art"
std::string_view DescriptorName(DescriptorKind kind);
// nullopt for an unknown name.
std::optional<DescriptorKind> DescriptorFromName(std::string_view name);
// Every descriptor the library implements, in the paper's order c1..c6.
std::vector<DescriptorKind> AllDescriptors();

}  // namespace silhouette
