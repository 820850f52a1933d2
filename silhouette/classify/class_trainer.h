// Trains one class's model for one descriptor from raw features of its positive and
// negative contours (Stiene 2006 sec. 4-5): for Eigen-CSS the class eigenspace is
// fitted on the positives first and every feature projected into it; then the SVM with
// cross-validated kernel choice. Immutable: thread-safe.
#pragma once

#include <vector>

#include "silhouette/classify/class_model.h"
#include "silhouette/classify/svm_classifier.h"
#include "silhouette/core/result.h"
#include "silhouette/descriptors/eigen_css_space.h"

namespace silhouette {

class ClassTrainer {
 public:
  struct Params {
    EigenCssSpace::Params eigenspace;
    SvmClassifier::Params svm;
    // Fewer examples than this make cross-validation meaningless.
    int min_positives = 3;
    int min_negatives = 3;
    Status Validate() const;
  };

  explicit ClassTrainer(const Params& params) : params_(params) {}

  // FailedPrecondition when there are too few positives / negatives (message says how
  // many there are and how many are needed); InvalidArgument for malformed features.
  Result<DescriptorModel> Train(DescriptorKind kind, const std::vector<FeatureVector>& positives,
                                const std::vector<FeatureVector>& negatives,
                                const SvmClassifier::Progress& progress = {}) const;

 private:
  Params params_;
};

}  // namespace silhouette
