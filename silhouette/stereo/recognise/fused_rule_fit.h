// The fused rule's fitted weights (StereoRecogniser::Params), written by
//   silhouette-eval stereo --split development --seed 1 --train-pairs 3 --steps 10 --negatives 10 --fit-rooms 1 --write-fit silhouette/stereo/recognise/fused_rule_fit.h
// from recognitions of the development split's validation rooms (neither training
// nor test rooms; tools/eval/stereo_evaluation.h). Do not edit by hand: rerun the
// command and commit this file with its report (docs/results/stereo_fit.md).
// Validation: 589 of 660 pairs correct (589 with the weights before the fit).
#pragma once

namespace silhouette::fitted {

struct FusedRuleWeights {
  double weight_scale, weight_colour, weight_shape, error_p_scale, max_error_p, min_score;
};

inline constexpr FusedRuleWeights kFusedRule = {0.10, 0.80, 0.10, 20.0, 30.0, 0.75};

}  // namespace silhouette::fitted
