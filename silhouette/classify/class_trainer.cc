#include "silhouette/classify/class_trainer.h"

#include <algorithm>
#include <string>
#include <utility>

namespace silhouette {
namespace {

Status CheckFeatures(const std::vector<FeatureVector>& v, const char* name, Eigen::Index dim) {
  for (size_t i = 0; i < v.size(); ++i) {
    if (v[i].size() != dim) {
      return Status::InvalidArgument(std::string(name) + "[" + std::to_string(i) + "]: size " +
                                     std::to_string(v[i].size()) + ", expected " +
                                     std::to_string(dim));
    }
    if (!v[i].allFinite()) {
      return Status::InvalidArgument(std::string(name) + "[" + std::to_string(i) + "]: not finite");
    }
  }
  return Status::Ok();
}

}  // namespace

Status ClassTrainer::Params::Validate() const {
  SILHOUETTE_RETURN_IF_ERROR(eigenspace.Validate());
  SILHOUETTE_RETURN_IF_ERROR(svm.Validate());
  // The SVM needs two of each class to cross-validate at all.
  if (min_positives < 2) {
    return Status::InvalidArgument("trainer.min_positives: must be >= 2, got " +
                                   std::to_string(min_positives));
  }
  if (min_negatives < 2) {
    return Status::InvalidArgument("trainer.min_negatives: must be >= 2, got " +
                                   std::to_string(min_negatives));
  }
  return Status::Ok();
}

Result<DescriptorModel> ClassTrainer::Train(DescriptorKind kind,
                                            const std::vector<FeatureVector>& positives,
                                            const std::vector<FeatureVector>& negatives,
                                            const Groups& groups,
                                            const SvmClassifier::Progress& progress,
                                            std::vector<double>* cv_scores) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  const std::vector<DescriptorKind> known = AllDescriptors();
  if (std::find(known.begin(), known.end(), kind) == known.end()) {
    return Status::InvalidArgument("descriptor kind " + std::to_string(static_cast<int>(kind)) +
                                   ": unknown");
  }
  const std::string what(DescriptorName(kind));
  const int p = static_cast<int>(positives.size());
  const int n = static_cast<int>(negatives.size());
  if (p < params_.min_positives || n < params_.min_negatives) {
    return Status::FailedPrecondition(what + ": too few training examples: " + std::to_string(p) +
                                      " positive (need " + std::to_string(params_.min_positives) +
                                      "), " + std::to_string(n) + " negative (need " +
                                      std::to_string(params_.min_negatives) + ")");
  }
  const bool grouped = !groups.positives.empty() || !groups.negatives.empty();
  if (grouped && (groups.positives.size() != positives.size() ||
                  groups.negatives.size() != negatives.size())) {
    return Status::InvalidArgument(what + ": groups: " + std::to_string(groups.positives.size()) +
                                   " positive and " + std::to_string(groups.negatives.size()) +
                                   " negative groups for " + std::to_string(p) + " and " +
                                   std::to_string(n) + " examples");
  }
  const Eigen::Index dim = positives[0].size();
  SILHOUETTE_RETURN_IF_ERROR(CheckFeatures(positives, "positives", dim).WithPrefix(what));
  SILHOUETTE_RETURN_IF_ERROR(CheckFeatures(negatives, "negatives", dim).WithPrefix(what));

  // Rows 0..p-1 are the positives, then the negatives.
  std::vector<FeatureVector> inputs;
  inputs.reserve(p + n);
  inputs.insert(inputs.end(), positives.begin(), positives.end());
  inputs.insert(inputs.end(), negatives.begin(), negatives.end());
  std::vector<int> labels(p + n, 0);
  std::fill(labels.begin(), labels.begin() + p, 1);

  SvmClassifier::TrainOptions options;
  options.progress = progress;
  options.cv_scores = cv_scores;
  if (grouped) {
    options.groups = groups.positives;
    options.groups.insert(options.groups.end(), groups.negatives.begin(), groups.negatives.end());
  }
  std::optional<EigenCssSpace> space;  // the fit on all rows: the model's eigenspace
  if (kind == DescriptorKind::kEigenCss) {
    // Sec. 3: the class's own eigenspace from its positives; negatives are projected
    // into it as any contour is at detection.
    options.fitted_map = [&](const std::vector<int>& rows) -> Result<std::vector<FeatureVector>> {
      std::vector<FeatureVector> fit_positives;
      for (int r : rows) {
        if (r < p) fit_positives.push_back(inputs[r]);
      }
      Result<EigenCssSpace> fitted = EigenCssSpace::Fit(fit_positives, params_.eigenspace);
      if (!fitted.ok()) return fitted.status().WithPrefix(what + " eigenspace");
      std::vector<FeatureVector> projected;
      projected.reserve(inputs.size());
      for (const FeatureVector& x : inputs) projected.push_back(fitted->Project(x));
      if (rows.size() == inputs.size()) space = std::move(*fitted);
      return projected;
    };
  }

  Result<SvmClassifier> svm = SvmClassifier::Train(inputs, labels, params_.svm, options);
  if (!svm.ok()) return svm.status().WithPrefix(what + " svm");
  return DescriptorModel{kind, std::move(space), std::move(*svm), p, n};
}

}  // namespace silhouette
