// A binary SVM on one descriptor's features for one class (Stiene 2006 sec. 4), using
// OpenCV's ml::SVM (C-SVC; libsvm's solver). Features are standardised (per-dimension
// mean and scale, kept with the model). At training, the kernel (linear, polynomial
// d = 2, radial) and C / gamma are chosen by stratified (optionally grouped: one scan's
// contours in one fold) k-fold cross-validated ROC AUC,
// as the paper picks the best kernel per descriptor by AUC; the final model is then
// trained on all data, and its decision threshold is the best-accuracy threshold of the
// cross-validated scores. Immutable after training: Score() is thread-safe.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "silhouette/core/result.h"
#include "silhouette/descriptors/descriptor_kind.h"

namespace cv::ml {
class SVM;
}

namespace silhouette {

// Stored as integers: never renumber.
enum class Kernel : int { kLinear = 0, kPolynomial = 1, kRadial = 2 };
const char* KernelName(Kernel k);  // "linear", "polynomial", "radial"

class SvmClassifier {
 public:
  struct Params {
    // Kernels tried (paper: all three, the best by AUC wins).
    std::vector<Kernel> kernels = {Kernel::kLinear, Kernel::kPolynomial, Kernel::kRadial};
    // Soft-margin penalties tried.
    std::vector<double> c_values = {0.1, 1.0, 10.0, 100.0};
    // Radial gammas tried, as multiples of 1/dimension (features are standardised, so
    // 1/d is libsvm's usual scale). The paper's sigma = 1 of exp(-|x-x'|^2 / 2 sigma^2)
    // is gamma = 0.5 in absolute terms; add it with `radial_gamma_absolute`.
    std::vector<double> radial_gamma_scales = {0.25, 1.0, 4.0};
    std::vector<double> radial_gamma_absolute = {0.5};
    // Polynomial (gamma x.x' + coef0)^degree; paper d = 2, (x.x')^2 so coef0 = 0;
    // gamma = 1/d keeps values of standardised features in range.
    int polynomial_degree = 2;
    double polynomial_coef0 = 0.0;
    // Folds of the stratified cross-validation (fewer when a class has fewer examples).
    int cv_folds = 5;
    // Seeds the fold assignment so training is reproducible.
    uint64_t seed = 1;
    // Solver stop: iterations and epsilon of libsvm's SMO.
    int max_iterations = 20000;
    double epsilon = 1e-4;
    Status Validate() const;
  };

  struct Selection {
    Kernel kernel = Kernel::kLinear;
    double c = 1;
    double gamma = 1;        // unused by linear
    int degree = 2;          // polynomial only
    double coef0 = 0;        // polynomial only
    double cv_auc = 0;       // of the chosen setting
    double threshold = 0;    // on Score(); positive when Score() >= threshold
    double cv_accuracy = 0;  // at that threshold
  };

  // Called after each (kernel, C, gamma) setting with the fraction done.
  using Progress = std::function<void(double fraction, const std::string& what)>;
  // Fits a map on the examples `fit_rows` alone and returns every example's mapped
  // feature (one size, finite), or an error.
  using FittedMap =
      std::function<Result<std::vector<FeatureVector>>(const std::vector<int>& fit_rows)>;

  // What training may know beyond features and labels; every default is "nothing".
  struct TrainOptions {
    // The group of each example (the scan a contour came from: its training views are
    // near copies), one per example. A group never spans two folds (cv_folds.h), so
    // the CV AUC that picks the kernel and the CV scores that set the threshold are of
    // unseen scans, as at detection. Empty, or fewer than 2 groups of each class: one
    // group per example.
    std::vector<int64_t> groups;
    // A map fitted on training data only, such as the class eigenspace of Eigen-CSS
    // (sec. 3): called with each fold's training rows and finally with all rows, so a
    // held-out example is mapped by a fit that never saw it. The returned model scores
    // features mapped by the all-rows fit. Empty: features used as given.
    FittedMap fitted_map;
    Progress progress;
    // When set, receives each example's held-out score under the chosen setting (the
    // pool the threshold is chosen on), in the order of `features`: what a calibration
    // of a combined decision needs (classify/combined_calibration.h).
    std::vector<double>* cv_scores = nullptr;
  };

  // labels: 1 positive, 0 negative; all vectors the same size, finite.
  // InvalidArgument when a class has fewer than 2 examples, data is malformed or
  // `groups` has the wrong size; errors of `fitted_map` with a prefix.
  static Result<SvmClassifier> Train(const std::vector<FeatureVector>& features,
                                     const std::vector<int>& labels, const Params& params,
                                     const TrainOptions& options);
  static Result<SvmClassifier> Train(const std::vector<FeatureVector>& features,
                                     const std::vector<int>& labels, const Params& params) {
    return Train(features, labels, params, TrainOptions());
  }

  // Signed decision value, larger = more like the class (sign fixed so that positives
  // score high whatever OpenCV's label order). Requires x.size() == dimension().
  double Score(const FeatureVector& x) const;
  bool Decide(const FeatureVector& x) const { return Score(x) >= selection_.threshold; }

  const Selection& selection() const { return selection_; }
  int dimension() const { return static_cast<int>(mean_.size()); }

  // Persistence: OpenCV's own model text plus the standardisation and selection.
  std::string SerializeModel() const;  // OpenCV ml YAML of the trained SVM
  const Eigen::VectorXd& feature_mean() const { return mean_; }
  const Eigen::VectorXd& feature_scale() const { return scale_; }
  double score_sign() const { return sign_; }
  static Result<SvmClassifier> FromParts(const std::string& opencv_model, Eigen::VectorXd mean,
                                         Eigen::VectorXd scale, double score_sign,
                                         const Selection& selection);

 private:
  SvmClassifier() = default;
  std::shared_ptr<cv::ml::SVM> svm_;
  Eigen::VectorXd mean_;
  Eigen::VectorXd scale_;
  double sign_ = 1;
  Selection selection_;
};

}  // namespace silhouette
