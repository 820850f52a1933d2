// The decision threshold of a class's combined vote c7 (Stiene 2006 sec. 5), chosen for
// a target false-positive rate per candidate on cross-validated negatives instead of the
// paper's margin 0. Best-accuracy thresholds of each descriptor's SVM, summed, put half
// of the persons of scans from another simulator below margin 0 while their margins
// still ranked above almost every negative: the ranking transfers, the threshold does
// not. A rate on held-out negatives says what a user will see (false alarms per
// candidate) and the recall at that rate is the promise made. Pure functions.
#pragma once

#include <limits>
#include <vector>

#include "silhouette/core/result.h"

namespace silhouette {

struct CombinedCalibration {
  // On the combined margin sum_d (score_d - threshold_d): positive at or above it.
  double threshold = 0;
  double target_fp_rate = 0;   // what was asked; 0: uncalibrated (the paper's margin 0)
  double cv_fp_rate = 0;       // the held-out negatives' share at or above `threshold`
  double expected_recall = 0;  // the held-out positives' share at or above it
  int positives = 0;           // held-out examples it was chosen on
  int negatives = 0;
};

struct CombinedCalibrationParams {
  // False positives per candidate the threshold allows on held-out negatives. A scan
  // has 20-60 candidates: 0.2 % is about one false alarm in ten to twenty scans.
  double target_fp_rate = 0.002;
  // The threshold is never placed above this margin: calibration only lowers it from
  // here where the held-out negatives leave room. Unbounded, it followed a training
  // set's few highest negatives up and down: on the heldout_dev scans 1 of 20 unseen
  // persons was found instead of 8 (docs/EVALUATION_HELDOUT.md). Ours, -1 rather than
  // the paper's 0, chosen on the development data through the API: the shipped person
  // model's 0.2 % quantile of cross-validated negatives lies above 0, so its threshold
  // sat on the cap, while unseen persons fall just below it; between 0 and -1 the wild
  // dev scans gain 3 persons (16 -> 19 of 40) and heldout_dev 2 (13 -> 15 of 20) with
  // no false positive more, a class from 10 wild dev scans 4 (11 -> 15) with one more;
  // below -1.5 false positives rise on both (docs/EVALUATION_RANGE.md).
  double max_threshold = -1.0;
  Status Validate() const;
};

// The c7 margin of each held-out example from its per-descriptor held-out scores:
// sum over d of (cv_scores[d][i] - thresholds[d]). NaN where an example lacks a score
// of some descriptor (no feature), or a score is not finite. InvalidArgument when the
// lists' sizes disagree.
Result<std::vector<double>> CombinedMargins(const std::vector<std::vector<double>>& cv_scores,
                                            const std::vector<double>& thresholds);

// The smallest threshold (<= max_threshold) at which at most target_fp_rate of the
// negatives' margins reach it, placed midway between the two negatives around the
// quantile. NaN margins are left out. InvalidArgument for bad params or when either
// class has no finite margin.
Result<CombinedCalibration> CalibrateCombined(const std::vector<double>& positive_margins,
                                              const std::vector<double>& negative_margins,
                                              const CombinedCalibrationParams& params);

}  // namespace silhouette
