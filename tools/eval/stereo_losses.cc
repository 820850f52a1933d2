#include "tools/eval/stereo_losses.h"

#include <algorithm>
#include <string>

namespace silhouette::eval {

const char* FusedLossName(FusedLoss loss) {
  switch (loss) {
    case FusedLoss::kColoursNotFound:
      return "colours not found";
    case FusedLoss::kNotInRightView:
      return "not in the right view";
    case FusedLoss::kNotMeasurable:
      return "not measurable";
    case FusedLoss::kLargerThanTrained:
      return "larger than trained";
    case FusedLoss::kSmallerThanTrained:
      return "smaller than trained";
    case FusedLoss::kScoreTooLow:
      return "score too low";
    case FusedLoss::kRefusedFlat:
      return "refused as flat";
    case FusedLoss::kAnotherClassFirst:
      return "another class first";
  }
  return "?";
}

FusedLoss ClassifyFusedLoss(const std::vector<StereoCandidate>& candidates,
                            const std::vector<StereoClassModel>& models, int true_model,
                            const StereoRecogniser::Params& params) {
  const auto c = std::find_if(candidates.begin(), candidates.end(),
                              [&](const StereoCandidate& x) { return x.model == true_model; });
  if (c == candidates.end()) return FusedLoss::kColoursNotFound;
  if (!c->measured) {
    // The stages' messages: the segmenter's NotFound names the image it searched; a right
    // view without the object is the segmenter's or the marked match's "right image".
    const std::string& why = c->why_not;
    if (why.find("right image") != std::string::npos) return FusedLoss::kNotInRightView;
    if (why.find("NOT_FOUND") != std::string::npos ||
        why.find("colours not in the image") != std::string::npos) {
      return FusedLoss::kColoursNotFound;
    }
    return FusedLoss::kNotMeasurable;
  }
  if (c->rule_error_p > params.max_error_p_fused) {
    const StereoClassModel& m = models[true_model];
    const bool by_silhouette = m.train_silhouette_scale_m > 0;
    const double measured = by_silhouette ? c->silhouette_scale_m : c->scale_m;
    const double trained =
        by_silhouette ? std::max(m.train_silhouette_scale_m, m.train_region_silhouette_scale_m)
                      : m.train_scale_m;
    return measured > trained ? FusedLoss::kLargerThanTrained : FusedLoss::kSmallerThanTrained;
  }
  if (c->flat) return FusedLoss::kRefusedFlat;
  if (!c->accepted) return FusedLoss::kScoreTooLow;
  return FusedLoss::kAnotherClassFirst;
}

}  // namespace silhouette::eval
