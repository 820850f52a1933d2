// What recognition needs of one trained object class: per descriptor, the optional
// eigenspace (Eigen-CSS only) and the SVM. Immutable once built; shared between
// request threads through shared_ptr<const ClassModel>.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "silhouette/classify/combined_calibration.h"
#include "silhouette/classify/svm_classifier.h"
#include "silhouette/descriptors/descriptor_kind.h"
#include "silhouette/descriptors/eigen_css_space.h"

namespace silhouette {

struct DescriptorModel {
  DescriptorKind kind = DescriptorKind::kEigenCss;
  std::optional<EigenCssSpace> eigenspace;  // set for kEigenCss
  SvmClassifier svm;
  int positives = 0;  // training set sizes, for reports
  int negatives = 0;

  // The SVM's input for a raw descriptor feature (projected when an eigenspace is set).
  FeatureVector ClassifierInput(const FeatureVector& raw) const;
  // svm.Score(ClassifierInput(raw)).
  double Score(const FeatureVector& raw) const;
};

struct ClassModel {
  int64_t class_id = 0;
  std::string class_name;
  int64_t version = 0;  // assigned by the model store, 1, 2, ...
  std::vector<DescriptorModel> descriptors;
  // Threshold of the vote over all `descriptors` (combined_calibration.h); a request
  // that uses only some of them decides at the paper's margin 0.
  CombinedCalibration calibration;

  const DescriptorModel* Find(DescriptorKind kind) const;
  // The mean cross-validated AUC over the descriptors (reported at training).
  double MeanCvAuc() const;
};

}  // namespace silhouette
