// Fits one class's range model from stored training contours: an eigenspace and an SVM
// per descriptor (Stiene 2006 sec. 3-5), then the threshold of their combined vote
// calibrated on the held-out margins (classify/combined_calibration.h). Also decides
// which other classes may lend their positives as negatives: never a class of the same
// kind of object (a second person class), detected by how many of its positives this
// class's own model takes for its own. Plain functions of the service core: no store,
// no gRPC.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "model_store/model_store.h"
#include "silhouette/classify/class_model.h"
#include "silhouette/classify/class_trainer.h"
#include "silhouette/contours/contour_augmentation.h"
#include "silhouette/descriptors/contour_descriptors.h"

namespace silhouette {

struct ClassFitInput {
  std::vector<DescriptorKind> descriptors;
  // The class's own contours (positives and negatives), and contours of other classes
  // that count as negatives (their positives, whatever their flag says).
  const std::vector<StoredContour>* own = nullptr;
  std::vector<const StoredContour*> other_negatives;
  // 0: the paper's margin 0, no calibration.
  CombinedCalibrationParams calibration;
  // Variants of the own positives trained beside them (grouped with their example in
  // the cross-validation, left out of the calibration); computes their features.
  ContourAugmentationParams augmentation;
  const ContourDescriptors* descriptors_of = nullptr;  // required when augmenting
};

// progress(fraction of this fit, what).
using FitProgress = std::function<void(double, const std::string&)>;

// FailedPrecondition when a descriptor has too few examples (ClassTrainer's message);
// InvalidArgument for bad augmentation params.
// Every contour must carry a feature for the descriptors it is to be used with (the
// caller computes the missing ones).
Result<ClassModel> FitClassModel(const ClassTrainer& trainer, const ClassFitInput& input,
                                 const FitProgress& progress);

// The share of `positives` that `model`'s combined vote decides to be its class (at
// its threshold); contours without every descriptor's feature are left out; 0 when
// none is left.
double ShareTakenAsOwn(const ClassModel& model, const std::vector<const StoredContour*>& positives);

// Another class whose positives a class's first model takes for its own at or above
// this share is of the same kind of object (a second person class): its positives
// would teach the class to reject its own kind.
inline constexpr double kSameKindShare = 0.5;

}  // namespace silhouette
