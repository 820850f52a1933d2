#include "silhouette/descriptors/descriptor_kind.h"

namespace silhouette {

std::string_view DescriptorName(DescriptorKind kind) {
  switch (kind) {
    case DescriptorKind::kEigenCss:
      return "eigen_css";
  }
  return "unknown";
}

std::optional<DescriptorKind> DescriptorFromName(std::string_view name) {
  for (DescriptorKind kind : AllDescriptors()) {
    if (DescriptorName(kind) == name) return kind;
  }
  return std::nullopt;
}

std::vector<DescriptorKind> AllDescriptors() { return {DescriptorKind::kEigenCss}; }

}  // namespace silhouette
