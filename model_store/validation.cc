#include "model_store/validation.h"

#include <cmath>
#include <set>
#include <string_view>

namespace silhouette::internal {
namespace {

constexpr size_t kMaxNameBytes = 128;
constexpr size_t kMaxDescriptionBytes = 4096;

// Decodes one UTF-8 code point at s[*i], advancing *i; -1 for an invalid sequence
// (overlong, surrogate, beyond U+10FFFF or truncated).
int32_t NextCodePoint(std::string_view s, size_t* i) {
  const auto byte = [&](size_t k) { return static_cast<uint8_t>(s[k]); };
  const uint8_t b0 = byte(*i);
  int len = 0;
  int32_t cp = 0;
  if (b0 < 0x80) {
    ++*i;
    return b0;
  } else if ((b0 & 0xE0) == 0xC0) {
    len = 2, cp = b0 & 0x1F;
  } else if ((b0 & 0xF0) == 0xE0) {
    len = 3, cp = b0 & 0x0F;
  } else if ((b0 & 0xF8) == 0xF0) {
    len = 4, cp = b0 & 0x07;
  } else {
    return -1;
  }
  if (*i + len > s.size()) return -1;
  for (int k = 1; k < len; ++k) {
    if ((byte(*i + k) & 0xC0) != 0x80) return -1;
    cp = (cp << 6) | (byte(*i + k) & 0x3F);
  }
  static constexpr int32_t kMinForLength[] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < kMinForLength[len] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return -1;
  *i += len;
  return cp;
}

}  // namespace

// Class names and example sources: shown to users and used as keys.
Status ValidateName(const std::string& field, const std::string& name) {
  if (name.empty()) return Status::InvalidArgument(field + ": empty");
  if (name.size() > kMaxNameBytes) {
    return Status::InvalidArgument(field + ": " + std::to_string(name.size()) + " bytes, at most " +
                                   std::to_string(kMaxNameBytes));
  }
  for (size_t i = 0; i < name.size();) {
    const size_t at = i;
    const int32_t cp = NextCodePoint(name, &i);
    if (cp < 0)
      return Status::InvalidArgument(field + ": invalid UTF-8 at byte " + std::to_string(at));
    if (cp < 0x20 || (cp >= 0x7F && cp < 0xA0)) {
      return Status::InvalidArgument(field + ": control character at byte " + std::to_string(at));
    }
  }
  return Status::Ok();
}

Status ValidateDescription(const std::string& text) {
  if (text.size() > kMaxDescriptionBytes) {
    return Status::InvalidArgument("class.description: " + std::to_string(text.size()) +
                                   " bytes, at most " + std::to_string(kMaxDescriptionBytes));
  }
  for (size_t i = 0; i < text.size();) {
    const size_t at = i;
    const int32_t cp = NextCodePoint(text, &i);
    if (cp <= 0) {
      return Status::InvalidArgument("class.description: invalid UTF-8 or NUL at byte " +
                                     std::to_string(at));
    }
  }
  return Status::Ok();
}

bool KnownDescriptor(int64_t value) {
  for (DescriptorKind kind : AllDescriptors()) {
    if (static_cast<int64_t>(kind) == value) return true;
  }
  return false;
}

namespace {

bool AllFinite(const Eigen::MatrixXd& m) { return m.allFinite(); }

Status ValidateFeatures(const std::string& field,
                        const std::map<DescriptorKind, FeatureVector>& f) {
  for (const auto& [kind, vector] : f) {
    const std::string name = field + "[" + std::to_string(static_cast<int>(kind)) + "]";
    if (!KnownDescriptor(static_cast<int64_t>(kind))) {
      return Status::InvalidArgument(name + ": unknown descriptor");
    }
    if (vector.size() == 0) return Status::InvalidArgument(name + ": empty");
    if (!vector.allFinite()) return Status::InvalidArgument(name + ": not finite");
  }
  return Status::Ok();
}

}  // namespace

Status ValidateExamples(const std::vector<NewExample>& examples) {
  for (size_t i = 0; i < examples.size(); ++i) {
    const std::string field = "examples[" + std::to_string(i) + "]";
    SILHOUETTE_RETURN_IF_ERROR(ValidateName(field + ".source", examples[i].source));
    for (size_t j = 0; j < examples[i].contours.size(); ++j) {
      const StoredContour& c = examples[i].contours[j];
      const std::string cf = field + ".contours[" + std::to_string(j) + "]";
      if (c.view_index < 0) return Status::InvalidArgument(cf + ".view_index: negative");
      if (c.points.empty()) return Status::InvalidArgument(cf + ".points: empty");
      SILHOUETTE_RETURN_IF_ERROR(ValidateFeatures(cf + ".features", c.features));
    }
  }
  return Status::Ok();
}

Status ValidateContourFeatures(const std::vector<ContourFeature>& features) {
  for (size_t i = 0; i < features.size(); ++i) {
    const std::string field = "features[" + std::to_string(i) + "]";
    if (features[i].contour_id <= 0) {
      return Status::InvalidArgument(field + ".contour_id: must be positive");
    }
    SILHOUETTE_RETURN_IF_ERROR(ValidateFeatures(field, {{features[i].kind, features[i].vector}}));
  }
  return Status::Ok();
}

Status ValidateModel(const ClassModel& model) {
  if (model.descriptors.empty()) return Status::InvalidArgument("model.descriptors: empty");
  const CombinedCalibration& c = model.calibration;
  if (!std::isfinite(c.threshold)) {
    return Status::InvalidArgument("model.calibration.threshold: not finite");
  }
  for (const double share : {c.target_fp_rate, c.cv_fp_rate, c.expected_recall}) {
    if (!(share >= 0 && share <= 1)) {
      return Status::InvalidArgument("model.calibration: a rate outside [0, 1]");
    }
  }
  if (c.positives < 0 || c.negatives < 0) {
    return Status::InvalidArgument("model.calibration: negative example count");
  }
  std::set<DescriptorKind> seen;
  for (size_t i = 0; i < model.descriptors.size(); ++i) {
    const DescriptorModel& d = model.descriptors[i];
    const std::string field = "model.descriptors[" + std::to_string(i) + "]";
    if (!KnownDescriptor(static_cast<int64_t>(d.kind))) {
      return Status::InvalidArgument(field + ".kind: unknown descriptor " +
                                     std::to_string(static_cast<int>(d.kind)));
    }
    if (!seen.insert(d.kind).second) return Status::InvalidArgument(field + ".kind: repeated");
    if (d.positives < 0 || d.negatives < 0) {
      return Status::InvalidArgument(field + ": negative training set size");
    }
    const SvmClassifier& svm = d.svm;
    const SvmClassifier::Selection& s = svm.selection();
    if (svm.dimension() == 0 || svm.feature_scale().size() != svm.feature_mean().size()) {
      return Status::InvalidArgument(field + ".svm: feature_mean and feature_scale sizes " +
                                     std::to_string(svm.feature_mean().size()) + ", " +
                                     std::to_string(svm.feature_scale().size()));
    }
    if (!AllFinite(svm.feature_mean()) || !AllFinite(svm.feature_scale()) ||
        !std::isfinite(svm.score_sign()) || !std::isfinite(s.c) || !std::isfinite(s.gamma) ||
        !std::isfinite(s.coef0) || !std::isfinite(s.threshold) || !std::isfinite(s.cv_auc) ||
        !std::isfinite(s.cv_accuracy)) {
      return Status::InvalidArgument(field + ".svm: not finite");
    }
    if (!d.eigenspace) continue;
    const EigenCssSpace& e = *d.eigenspace;
    if (e.input_dimension() == 0 || e.basis_size() == 0 ||
        e.singular_values().size() != e.basis_size() ||
        e.class_mean().size() != e.input_dimension()) {
      return Status::InvalidArgument(field + ".eigenspace: inconsistent sizes");
    }
    if (!AllFinite(e.basis()) || !AllFinite(e.class_mean()) || !AllFinite(e.singular_values())) {
      return Status::InvalidArgument(field + ".eigenspace: not finite");
    }
    if (svm.dimension() != e.basis_size()) {
      return Status::InvalidArgument(field + ".svm: dimension " + std::to_string(svm.dimension()) +
                                     " is not the eigenspace's basis size " +
                                     std::to_string(e.basis_size()));
    }
  }
  return Status::Ok();
}

Status ValidateStereoExamples(const std::vector<StereoExample>& examples) {
  for (size_t i = 0; i < examples.size(); ++i) {
    const StereoExample& e = examples[i];
    const std::string field = "stereo_examples[" + std::to_string(i) + "]";
    const size_t regions = e.colour.regions.size();
    if (regions < 1 || regions > 2) {
      return Status::InvalidArgument(field + ".colour.regions: " + std::to_string(regions) +
                                     ", expected 1 or 2");
    }
    for (size_t r = 0; r < regions; ++r) {
      const ColourDescriptor::Region& region = e.colour.regions[r];
      const std::string at = field + ".colour.regions[" + std::to_string(r) + "]";
      if (!region.mean.allFinite() || region.mean.minCoeff() < 0 || region.mean.maxCoeff() > 255) {
        return Status::InvalidArgument(at + ".mean: each of R, G, B must be in [0, 255]");
      }
      if (!(region.area_fraction >= 0 && region.area_fraction <= 1)) {
        return Status::InvalidArgument(at + ".area_fraction: must be in [0, 1]");
      }
      if (region.palette_index < -1) {
        return Status::InvalidArgument(at + ".palette_index: must be >= -1");
      }
    }
    if (!std::isfinite(e.scale_m) || e.scale_m < 0) {
      return Status::InvalidArgument(field + ".scale_m: must be finite and >= 0");
    }
    if (!std::isfinite(e.silhouette_scale_m) || e.silhouette_scale_m < 0) {
      return Status::InvalidArgument(field + ".silhouette_scale_m: must be finite and >= 0");
    }
    if (!std::isfinite(e.region_silhouette_scale_m) || e.region_silhouette_scale_m < 0) {
      return Status::InvalidArgument(field + ".region_silhouette_scale_m: must be finite and >= 0");
    }
    if (e.scale_m == 0 && e.silhouette_scale_m == 0) {
      return Status::InvalidArgument(field + ": neither scale_m nor silhouette_scale_m is set");
    }
    if (e.matches < 0) return Status::InvalidArgument(field + ".matches: negative");
    if (e.boundary.size() < 3) {
      return Status::InvalidArgument(field + ".boundary: " + std::to_string(e.boundary.size()) +
                                     " points, at least 3 needed");
    }
  }
  return Status::Ok();
}

Status ValidateKeepVersions(int keep) {
  if (keep >= 1) return Status::Ok();
  return Status::InvalidArgument(
      "keep_versions: must be >= 1 (the newest version is always kept), got " +
      std::to_string(keep));
}

Status VersionNotFound(int64_t class_id, int64_t version) {
  return Status::NotFound("class id " + std::to_string(class_id) + ": version " +
                          std::to_string(version) + ": not found");
}

}  // namespace silhouette::internal
