// ROC analysis of a scored binary classifier (Stiene 2006 sec. 5; Fawcett's ROC):
// TP rate = tp / (tp + fn), FP rate = fp / (fp + tn) at every score threshold.
#pragma once

#include <vector>

#include "silhouette/core/result.h"

namespace silhouette {

struct RocPoint {
  double threshold;  // predict positive when score >= threshold
  double fp_rate;
  double tp_rate;
};

struct RocCurve {
  // From (0,0) (threshold +inf) to (1,1); one point per distinct score.
  std::vector<RocPoint> points;
  double auc = 0;  // trapezoid area; ties count one half, as the Mann-Whitney U
};

// `labels` 1 = positive, 0 = negative. InvalidArgument when sizes differ, a score is not
// finite, or either class is empty.
Result<RocCurve> ComputeRoc(const std::vector<double>& scores, const std::vector<int>& labels);

// Counts positives (1) and negatives (0). InvalidArgument naming labels[i] for any other
// value. Shared by every caller that takes binary labels.
Status CountBinaryLabels(const std::vector<int>& labels, int* positives, int* negatives);

struct ThresholdChoice {
  double threshold;  // predict positive when score >= threshold
  double accuracy;   // (tp + tn) / n at that threshold
};
// The threshold of highest accuracy (the paper's "optimal threshold"), placed midway
// between adjacent distinct scores. Same preconditions as ComputeRoc.
Result<ThresholdChoice> BestAccuracyThreshold(const std::vector<double>& scores,
                                              const std::vector<int>& labels);

}  // namespace silhouette
