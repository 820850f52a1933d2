#include "silhouette/classify/combined_calibration.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>

namespace silhouette {
namespace {

std::vector<double> Finite(const std::vector<double>& v) {
  std::vector<double> out;
  out.reserve(v.size());
  for (double x : v) {
    if (std::isfinite(x)) out.push_back(x);
  }
  return out;
}

double ShareAtOrAbove(const std::vector<double>& v, double threshold) {
  if (v.empty()) return 0;
  const auto n = std::count_if(v.begin(), v.end(), [&](double x) { return x >= threshold; });
  return static_cast<double>(n) / static_cast<double>(v.size());
}

}  // namespace

Status CombinedCalibrationParams::Validate() const {
  if (!(target_fp_rate >= 0 && target_fp_rate < 1)) {
    std::ostringstream s;
    s << "target_fp_rate: must be in [0, 1), got " << target_fp_rate;
    return Status::InvalidArgument(s.str());
  }
  if (std::isnan(max_threshold)) return Status::InvalidArgument("max_threshold: NaN");
  return Status::Ok();
}

Result<std::vector<double>> CombinedMargins(const std::vector<std::vector<double>>& cv_scores,
                                            const std::vector<double>& thresholds) {
  if (cv_scores.size() != thresholds.size()) {
    return Status::InvalidArgument("cv_scores: " + std::to_string(cv_scores.size()) +
                                   " descriptors, thresholds: " +
                                   std::to_string(thresholds.size()));
  }
  if (cv_scores.empty()) return std::vector<double>{};
  const size_t n = cv_scores.front().size();
  std::vector<double> margins(n, 0.0);
  for (size_t d = 0; d < cv_scores.size(); ++d) {
    if (cv_scores[d].size() != n) {
      return Status::InvalidArgument("cv_scores[" + std::to_string(d) + "]: " +
                                     std::to_string(cv_scores[d].size()) + " examples, expected " +
                                     std::to_string(n));
    }
    for (size_t i = 0; i < n; ++i) {
      const double s = cv_scores[d][i];
      // A score at the float limit is the SVM's "no score": not a margin.
      margins[i] += std::isfinite(s) && std::abs(s) < 1e300 ? s - thresholds[d] : NAN;
    }
  }
  return margins;
}

Result<CombinedCalibration> CalibrateCombined(const std::vector<double>& positive_margins,
                                              const std::vector<double>& negative_margins,
                                              const CombinedCalibrationParams& params) {
  SILHOUETTE_RETURN_IF_ERROR(params.Validate());
  const std::vector<double> positives = Finite(positive_margins);
  std::vector<double> negatives = Finite(negative_margins);
  if (positives.empty() || negatives.empty()) {
    return Status::InvalidArgument("calibration needs held-out margins of both classes (" +
                                   std::to_string(positives.size()) + " positive, " +
                                   std::to_string(negatives.size()) + " negative)");
  }
  std::sort(negatives.begin(), negatives.end(), std::greater<double>());
  // At most `allowed` negatives may reach the threshold: place it between the
  // allowed-th highest negative and the next one above it.
  const auto allowed = static_cast<size_t>(
      std::floor(params.target_fp_rate * static_cast<double>(negatives.size())));
  double threshold;
  if (allowed >= negatives.size()) {
    threshold = negatives.back();
  } else if (allowed == 0) {
    // Fewer negatives than 1 / rate: none may pass, so just above the highest.
    threshold = std::nextafter(negatives.front(), INFINITY);
  } else {
    const double first_excluded = negatives[allowed];
    const double above = negatives[allowed - 1];
    threshold = above > first_excluded ? 0.5 * (first_excluded + above)
                                       : std::nextafter(first_excluded, INFINITY);
  }
  threshold = std::min(threshold, params.max_threshold);
  CombinedCalibration out;
  out.threshold = threshold;
  out.target_fp_rate = params.target_fp_rate;
  out.cv_fp_rate = ShareAtOrAbove(negatives, threshold);
  out.expected_recall = ShareAtOrAbove(positives, threshold);
  out.positives = static_cast<int>(positives.size());
  out.negatives = static_cast<int>(negatives.size());
  return out;
}

}  // namespace silhouette
