#include "tools/eval/stereo_fused_fit.h"

namespace silhouette::eval {

int FusedAnswer(const FitPair& pair, const StereoRecogniser::Params& params) {
  const StereoCandidate* best = nullptr;
  double best_score = 0;
  for (const StereoCandidate& c : pair.candidates) {
    if (!c.measured) continue;
    const double score = StereoRecogniser::FusedScore(params, c.rule_error_p, c.colour_similarity,
                                                      c.shape_similarity);
    if (best == nullptr || score > best_score) {
      best = &c;
      best_score = score;
    }
  }
  return best != nullptr && StereoRecogniser::FusedAccepted(params, best_score, best->rule_error_p)
             ? best->model
             : -1;
}

int CorrectAnswers(const std::vector<FitPair>& pairs, const StereoRecogniser::Params& params) {
  int correct = 0;
  for (const FitPair& p : pairs) correct += FusedAnswer(p, params) == p.true_model;
  return correct;
}

FusedFit FitFusedWeights(const std::vector<FitPair>& pairs, const StereoRecogniser::Params& base) {
  FusedFit fit;
  fit.params = base;
  fit.pairs = static_cast<int>(pairs.size());
  fit.base_correct = CorrectAnswers(pairs, base);
  fit.correct = -1;
  StereoRecogniser::Params p = base;
  for (int s = 0; s <= 10; ++s) {
    for (int c = 0; s + c <= 10; ++c) {
      const int h = 10 - s - c;
      p.weight_scale = s / 10.0;
      p.weight_colour = c / 10.0;
      p.weight_shape = h / 10.0;
      for (double scale : {3.0, 5.0, 10.0, 20.0}) {
        p.error_p_scale = scale;
        for (double max_error_p : {10.0, 15.0, 20.0, 30.0}) {
          p.max_error_p_fused = max_error_p;
          for (int t = 30; t <= 95; t += 5) {
            p.min_score = t / 100.0;
            const int correct = CorrectAnswers(pairs, p);
            if (correct > fit.correct) {
              fit.correct = correct;
              fit.params = p;
            }
          }
        }
      }
    }
  }
  // A tie with the weights in use keeps them: a refit after a change elsewhere moves the
  // defaults only when it answers more pairs.
  if (fit.correct == fit.base_correct) fit.params = base;
  return fit;
}

}  // namespace silhouette::eval
