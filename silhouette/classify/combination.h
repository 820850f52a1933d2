// The paper's classifier combination c7 (Stiene 2006 sec. 5): every descriptor's SVM
// of a class is applied to the contour; on a positive decision its SVM value is added,
// on a negative one subtracted; the contour goes to the class with the highest sum.
// With each SVM deciding at score >= threshold, "add on positive, subtract on negative"
// is the sum over descriptors of (score - threshold): the class's combined margin.
// Pure functions over immutable models: thread-safe.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "silhouette/classify/class_model.h"
#include "silhouette/descriptors/descriptor_kind.h"

namespace silhouette {

// The descriptors of `model` a request asks for: all it has when `wanted` is empty.
std::vector<const DescriptorModel*> UsedDescriptors(const ClassModel& model,
                                                    const std::vector<DescriptorKind>& wanted);

struct CombinedVote {
  double score = 0;      // sum of the SVM values
  // Sum of the thresholds, plus the class's calibrated threshold when every descriptor
  // of the class votes.
  double threshold = 0;
  int descriptors = 0;   // how many voted
  double margin() const { return score - threshold; }
};

// The c7 vote of one class. nullopt when it uses no descriptor, or when a descriptor it
// uses has no feature for this contour (degenerate for that descriptor: the contour
// cannot be that class).
std::optional<CombinedVote> CombineVotes(const ClassModel& model,
                                         const std::vector<DescriptorKind>& wanted,
                                         const ContourFeatures& features);

struct ClassDecision {
  const ClassModel* model = nullptr;
  CombinedVote vote;
};

// The class with the highest combined margin among those whose margin reaches
// `min_margin`; nullopt when none does. Ties go to the earlier model.
std::optional<ClassDecision> BestClass(const std::vector<std::shared_ptr<const ClassModel>>& models,
                                       const std::vector<DescriptorKind>& wanted,
                                       const ContourFeatures& features, double min_margin);

}  // namespace silhouette
