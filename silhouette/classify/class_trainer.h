// Trains one class's model for one descriptor from raw features of its positive and
// negative contours (Stiene 2006 sec. 4-5): the SVM with cross-validated kernel choice;
// for Eigen-CSS every feature is projected into the class eigenspace of the positives
// (sec. 3), fitted anew inside each cross-validation fold on that fold's training
// positives, so the CV figures are of contours the eigenspace never saw. Immutable:
// thread-safe.
#pragma once

#include <cstdint>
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

  // The group of each example (e.g. the id of the scan it came from), one per
  // positive and one per negative; see SvmClassifier::TrainOptions::groups. Empty: no
  // grouping.
  struct Groups {
    std::vector<int64_t> positives;
    std::vector<int64_t> negatives;
  };

  // FailedPrecondition when there are too few positives / negatives (message says how
  // many there are and how many are needed); InvalidArgument for malformed features or
  // groups of the wrong size. `cv_scores`, when given, receives the held-out score of
  // each positive, then each negative (SvmClassifier::TrainOptions::cv_scores).
  Result<DescriptorModel> Train(DescriptorKind kind, const std::vector<FeatureVector>& positives,
                                const std::vector<FeatureVector>& negatives,
                                const Groups& groups = {},
                                const SvmClassifier::Progress& progress = {},
                                std::vector<double>* cv_scores = nullptr) const;

 private:
  Params params_;
};

}  // namespace silhouette
