// The fused rule's fitted weights (StereoRecogniser::Params), written by
//   silhouette-eval stereo --split development ... --write-fit (not yet run)
// Do not edit by hand: rerun the command and commit this file with its report
// (docs/results/stereo_fit.md).
#pragma once

namespace silhouette::fitted {

struct FusedRuleWeights {
  double weight_scale, weight_colour, weight_shape, error_p_scale, max_error_p, min_score;
};

inline constexpr FusedRuleWeights kFusedRule = {0.10, 0.70, 0.20, 20.0, 30.0, 0.30};

}  // namespace silhouette::fitted
