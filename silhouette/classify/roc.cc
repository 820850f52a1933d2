#include "silhouette/classify/roc.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace silhouette {
namespace {

Status CheckScores(const std::vector<double>& scores, const std::vector<int>& labels,
                   int* positives, int* negatives) {
  if (scores.size() != labels.size()) {
    return Status::InvalidArgument("scores/labels: sizes differ (" + std::to_string(scores.size()) +
                                   " vs " + std::to_string(labels.size()) + ")");
  }
  for (size_t i = 0; i < scores.size(); ++i) {
    if (!std::isfinite(scores[i])) {
      return Status::InvalidArgument("scores[" + std::to_string(i) + "]: not finite");
    }
  }
  SILHOUETTE_RETURN_IF_ERROR(CountBinaryLabels(labels, positives, negatives));
  if (*positives == 0 || *negatives == 0) {
    return Status::InvalidArgument("labels: need both classes, got " + std::to_string(*positives) +
                                   " positive and " + std::to_string(*negatives) + " negative");
  }
  return Status::Ok();
}

// A threshold clearly above / below score s (a unit away, or relatively for large |s|),
// finite even near the end of the double range.
double Above(double s) {
  const double t = s + std::max(1.0, std::abs(s));
  return std::isfinite(t) ? t : std::numeric_limits<double>::max();
}
double Below(double s) {
  const double t = s - std::max(1.0, std::abs(s));
  return std::isfinite(t) ? t : std::numeric_limits<double>::lowest();
}

// Indices by descending score.
std::vector<size_t> ByDescendingScore(const std::vector<double>& scores) {
  std::vector<size_t> order(scores.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return scores[a] > scores[b]; });
  return order;
}

}  // namespace

Status CountBinaryLabels(const std::vector<int>& labels, int* positives, int* negatives) {
  *positives = 0;
  *negatives = 0;
  for (size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] == 1) {
      ++*positives;
    } else if (labels[i] == 0) {
      ++*negatives;
    } else {
      return Status::InvalidArgument("labels[" + std::to_string(i) + "]: must be 0 or 1, got " +
                                     std::to_string(labels[i]));
    }
  }
  return Status::Ok();
}

Result<RocCurve> ComputeRoc(const std::vector<double>& scores, const std::vector<int>& labels) {
  int p = 0, n = 0;
  SILHOUETTE_RETURN_IF_ERROR(CheckScores(scores, labels, &p, &n));
  const std::vector<size_t> order = ByDescendingScore(scores);

  RocCurve curve;
  curve.points.push_back({std::numeric_limits<double>::infinity(), 0.0, 0.0});
  // Lowering the threshold past a group of equal scores admits the whole group at once:
  // one point per distinct score, and a diagonal step (half credit) for mixed ties.
  int tp = 0, fp = 0;
  for (size_t i = 0; i < order.size();) {
    const double s = scores[order[i]];
    for (; i < order.size() && scores[order[i]] == s; ++i) {
      (labels[order[i]] == 1 ? tp : fp) += 1;
    }
    const RocPoint& prev = curve.points.back();
    const RocPoint next{s, static_cast<double>(fp) / n, static_cast<double>(tp) / p};
    curve.auc += (next.fp_rate - prev.fp_rate) * 0.5 * (next.tp_rate + prev.tp_rate);
    curve.points.push_back(next);
  }
  return curve;
}

Result<ThresholdChoice> BestAccuracyThreshold(const std::vector<double>& scores,
                                              const std::vector<int>& labels) {
  int p = 0, n = 0;
  SILHOUETTE_RETURN_IF_ERROR(CheckScores(scores, labels, &p, &n));
  const std::vector<size_t> order = ByDescendingScore(scores);
  const double total = static_cast<double>(scores.size());

  // Start above the highest score (everything negative), then admit one group of equal
  // scores at a time; the threshold sits midway to the next distinct score (or below
  // the lowest one). Ties in accuracy keep the higher threshold: negatives outnumber
  // positives in detection (sec. 5: ~1800 vs 100), so fewer false alarms are preferred.
  const double top = scores[order.front()];
  ThresholdChoice best{Above(top), n / total};
  int tp = 0, fp = 0;
  for (size_t i = 0; i < order.size();) {
    const double s = scores[order[i]];
    for (; i < order.size() && scores[order[i]] == s; ++i) {
      (labels[order[i]] == 1 ? tp : fp) += 1;
    }
    const double accuracy = (tp + (n - fp)) / total;
    if (accuracy > best.accuracy) {
      double threshold = Below(s);
      if (i < order.size()) {
        const double next = scores[order[i]];
        threshold = 0.5 * (s + next);
        if (!std::isfinite(threshold)) threshold = 0.5 * s + 0.5 * next;
        if (threshold <= next) threshold = s;  // adjacent doubles: the midpoint rounded down
      }
      best = {threshold, accuracy};
    }
  }
  return best;
}

}  // namespace silhouette
