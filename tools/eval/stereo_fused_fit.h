// Fits the fused rule's weights (StereoRecogniser::Params: weight_scale, weight_colour,
// weight_shape, error_p_scale, max_error_p_fused, min_score) to recognitions of
// validation pairs: rendered rooms that are neither training nor test rooms, so the test
// table is not tuned on itself. A grid search over the weights (steps of 0.1 on the
// simplex), four errorP scales, four errorP bounds and the acceptance threshold (0.30 to
// 0.95), maximising the pairs answered correctly (a pair without a registered object:
// no answer). Pure function: thread-safe.
#pragma once

#include <vector>

#include "silhouette/stereo/recognise/stereo_recogniser.h"

namespace silhouette::eval {

// One validation pair: the fused rule's candidates and the index (into the models) of
// the true class; -1 for a pair that shows none of them (right when nothing is answered).
struct FitPair {
  int true_model = -1;
  std::vector<StereoCandidate> candidates;
};

struct FusedFit {
  StereoRecogniser::Params params;  // `base` with the fitted fields
  int correct = 0, pairs = 0;       // of the fitted params on the validation pairs
  int base_correct = 0;             // of `base` itself
};

// REQUIRES: base.rule == StereoRule::kFused. A tie with `base` keeps `base`; other ties go
// to the first combination in grid order (weights, then errorP scale, errorP bound,
// threshold, each ascending).
FusedFit FitFusedWeights(const std::vector<FitPair>& pairs, const StereoRecogniser::Params& base);

// The model `params` answers for `pair`: the best-scoring measured candidate when it is
// accepted, else -1 (none).
int FusedAnswer(const FitPair& pair, const StereoRecogniser::Params& params);

// How many of `pairs` `params` answers correctly (FusedAnswer is the true model, -1 for
// a pair without one).
int CorrectAnswers(const std::vector<FitPair>& pairs, const StereoRecogniser::Params& params);

}  // namespace silhouette::eval
