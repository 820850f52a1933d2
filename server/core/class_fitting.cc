#include "server/core/class_fitting.h"

#include <cmath>

#include "silhouette/classify/combination.h"

namespace silhouette {

Result<ClassModel> FitClassModel(const ClassTrainer& trainer, const ClassFitInput& input,
                                 const FitProgress& progress) {
  // Every training contour, own then others'; held-out scores per descriptor and
  // contour (NaN: no feature) for the calibration of the combined vote.
  std::vector<const StoredContour*> contours;
  for (const StoredContour& c : *input.own) contours.push_back(&c);
  const size_t own_count = contours.size();
  contours.insert(contours.end(), input.other_negatives.begin(), input.other_negatives.end());
  // Augmented positives last: rows from `real_count` on are not held-out evidence.
  std::vector<StoredContour> augmented;
  if (input.augmentation.enabled && input.descriptors_of != nullptr) {
    for (const StoredContour& c : *input.own) {
      if (!c.positive) continue;
      Contour outline;
      outline.points = c.points;
      SILHOUETTE_ASSIGN_OR_RETURN(const std::vector<Contour> variants,
                                  AugmentContour(outline, input.augmentation));
      for (const Contour& v : variants) {
        StoredContour a;
        a.example_id = c.example_id;  // in its source's cross-validation fold
        a.view_index = c.view_index;
        a.positive = true;
        a.points = v.points;
        const std::vector<cv::Point2f> pts = ToFloatPoints(v);
        for (DescriptorKind kind : input.descriptors) {
          Result<FeatureVector> f = input.descriptors_of->Compute(kind, pts);
          if (f.ok()) a.features.emplace(kind, std::move(f).value());
        }
        augmented.push_back(std::move(a));
      }
    }
  } else if (input.augmentation.enabled) {
    return Status::InvalidArgument("augmentation: no descriptors to compute features with");
  }
  const size_t real_count = contours.size();
  for (const StoredContour& a : augmented) contours.push_back(&a);
  const auto is_positive = [&](size_t i) {
    return i >= real_count || (i < own_count && contours[i]->positive);
  };

  const std::vector<DescriptorKind>& kinds = input.descriptors;
  std::vector<std::vector<double>> cv_scores(kinds.size(),
                                             std::vector<double>(contours.size(), NAN));
  std::vector<double> thresholds;
  ClassModel model;
  for (size_t k = 0; k < kinds.size(); ++k) {
    const DescriptorKind kind = kinds[k];
    std::vector<FeatureVector> positives, negatives;
    std::vector<size_t> positive_rows, negative_rows;
    // Grouped by example: one scan's views never straddle a cross-validation fold.
    ClassTrainer::Groups groups;
    for (size_t i = 0; i < contours.size(); ++i) {
      const StoredContour& c = *contours[i];
      auto it = c.features.find(kind);
      if (it == c.features.end()) continue;
      const bool positive = is_positive(i);
      (positive ? positives : negatives).push_back(it->second);
      (positive ? groups.positives : groups.negatives).push_back(c.example_id);
      (positive ? positive_rows : negative_rows).push_back(i);
    }
    const double base = static_cast<double>(k) / kinds.size();
    const double span = 1.0 / kinds.size();
    const std::string name(DescriptorName(kind));
    std::vector<double> scores;
    SILHOUETTE_ASSIGN_OR_RETURN(DescriptorModel dm, trainer.Train(
                                                        kind, positives, negatives, groups,
                                                        [&](double f, const std::string& what) {
                                                          if (progress)
                                                            progress(base + span * f,
                                                                     name + ": " + what);
                                                        },
                                                        &scores));
    if (scores.size() == positive_rows.size() + negative_rows.size()) {
      for (size_t i = 0; i < positive_rows.size(); ++i) cv_scores[k][positive_rows[i]] = scores[i];
      for (size_t j = 0; j < negative_rows.size(); ++j) {
        cv_scores[k][negative_rows[j]] = scores[positive_rows.size() + j];
      }
    }
    thresholds.push_back(dm.svm.selection().threshold);
    model.descriptors.push_back(std::move(dm));
  }
  if (input.calibration.target_fp_rate > 0) {
    SILHOUETTE_ASSIGN_OR_RETURN(const std::vector<double> margins,
                                CombinedMargins(cv_scores, thresholds));
    std::vector<double> positive_margins, negative_margins;
    for (size_t i = 0; i < real_count; ++i) {
      (is_positive(i) ? positive_margins : negative_margins).push_back(margins[i]);
    }
    Result<CombinedCalibration> calibration =
        CalibrateCombined(positive_margins, negative_margins, input.calibration);
    // Without held-out margins of both kinds the paper's margin 0 stays.
    if (calibration.ok()) model.calibration = *calibration;
  }
  return model;
}

double ShareTakenAsOwn(const ClassModel& model,
                       const std::vector<const StoredContour*>& positives) {
  int scored = 0, taken = 0;
  for (const StoredContour* c : positives) {
    const std::optional<CombinedVote> vote = CombineVotes(model, {}, c->features);
    if (!vote) continue;
    ++scored;
    taken += vote->margin() >= 0;
  }
  return scored == 0 ? 0.0 : static_cast<double>(taken) / scored;
}

}  // namespace silhouette
