#include "silhouette/classify/combination.h"

#include <algorithm>

namespace silhouette {

std::vector<const DescriptorModel*> UsedDescriptors(const ClassModel& model,
                                                    const std::vector<DescriptorKind>& wanted) {
  std::vector<const DescriptorModel*> used;
  for (const DescriptorModel& d : model.descriptors) {
    if (wanted.empty() || std::find(wanted.begin(), wanted.end(), d.kind) != wanted.end()) {
      used.push_back(&d);
    }
  }
  return used;
}

std::optional<CombinedVote> CombineVotes(const ClassModel& model,
                                         const std::vector<DescriptorKind>& wanted,
                                         const ContourFeatures& features) {
  const std::vector<const DescriptorModel*> used = UsedDescriptors(model, wanted);
  if (used.empty()) return std::nullopt;
  CombinedVote vote;
  for (const DescriptorModel* d : used) {
    auto it = features.find(d->kind);
    if (it == features.end()) return std::nullopt;
    vote.score += d->Score(it->second);
    vote.threshold += d->svm.selection().threshold;
    ++vote.descriptors;
  }
  // The calibrated threshold is of the vote of every descriptor the class has.
  if (used.size() == model.descriptors.size()) vote.threshold += model.calibration.threshold;
  return vote;
}

std::optional<ClassDecision> BestClass(const std::vector<std::shared_ptr<const ClassModel>>& models,
                                       const std::vector<DescriptorKind>& wanted,
                                       const ContourFeatures& features, double min_margin) {
  std::optional<ClassDecision> best;
  for (const auto& model : models) {
    const std::optional<CombinedVote> vote = CombineVotes(*model, wanted, features);
    if (!vote || vote->margin() < min_margin) continue;
    if (!best || vote->margin() > best->vote.margin()) best = ClassDecision{model.get(), *vote};
  }
  return best;
}

}  // namespace silhouette
