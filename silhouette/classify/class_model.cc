#include "silhouette/classify/class_model.h"

#include <limits>

namespace silhouette {

FeatureVector DescriptorModel::ClassifierInput(const FeatureVector& raw) const {
  return eigenspace ? eigenspace->Project(raw) : raw;
}

double DescriptorModel::Score(const FeatureVector& raw) const {
  // A raw feature of the wrong size (descriptor Params differ from training) cannot be
  // like the class; Project would answer the origin, which might score anywhere.
  const Eigen::Index expected = eigenspace ? eigenspace->input_dimension() : svm.dimension();
  if (raw.size() != expected) return std::numeric_limits<double>::lowest();
  return svm.Score(ClassifierInput(raw));
}

const DescriptorModel* ClassModel::Find(DescriptorKind kind) const {
  for (const DescriptorModel& d : descriptors) {
    if (d.kind == kind) return &d;
  }
  return nullptr;
}

double ClassModel::MeanCvAuc() const {
  if (descriptors.empty()) return 0.0;
  double sum = 0;
  for (const DescriptorModel& d : descriptors) sum += d.svm.selection().cv_auc;
  return sum / static_cast<double>(descriptors.size());
}

}  // namespace silhouette
