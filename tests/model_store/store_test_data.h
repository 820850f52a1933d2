// What the model store tests store: a real trained model, contours with features,
// stereo examples, and the comparison of contours read back. Independent of the back
// end, so each store's tests (sqlite_store_test.cc, postgres_store_test.cc) check the
// same data.
#pragma once

#include <vector>

#include "model_store/model_store.h"

namespace silhouette::testing {

// A real model, trained once with the library: an Eigen-CSS eigenspace on the positives
// and an SVM on the projections, on two well-separated synthetic feature clouds.
struct TrainedStoreModel {
  DescriptorModel model;
  std::vector<FeatureVector> probes;  // raw features to score, half from each cloud
};
const TrainedStoreModel& TrainedModel();

// A one-descriptor model (TrainedModel's) for the class `info`.
ClassModel ModelFor(const ClassInfo& info);

// A contour of 5 + seed points with a 7-D Eigen-CSS feature, both depending on `seed`
// (values far from round, one near the smallest doubles, to catch lossy storage).
StoredContour MakeContour(int view, bool positive, int seed);

// One stored stereo pair: `regions` (1 or 2) colour regions, D = `scale`, silhouette
// scale 1.25 * scale, 17 matches, a 4-point boundary.
StereoExample MakeStereoExample(double scale, int regions);

// gtest expectations: same view, sign, points and features, bit for bit.
void ExpectSameContour(const StoredContour& want, const StoredContour& got);
// Same kind, sizes, eigenspace, SVM selection and standardisation, bit for bit, and
// the same score on every probe.
void ExpectSameModel(const DescriptorModel& want, const DescriptorModel& got);

// Saves an uncalibrated and then a calibrated version of `chair`'s model through
// `writer`, and expects `reader` (the same store, or another connection to it) to load
// the calibration and show it in ClassInfo; bad calibrations are refused and change
// nothing.
void ExpectCalibrationRoundTrip(ModelStore& writer, ModelStore& reader, const ClassInfo& chair);

// Saves three versions of `info`'s model through `writer` (told apart by their decision
// thresholds), and expects through `reader`: ListVersions oldest first with the newest
// active; ActivateVersion rolling back to version 1 (LoadActiveModels and ClassInfo
// follow, its model bit for bit); NotFound for a version not stored or an unknown class;
// PruneVersions(1) keeping the active version 1 and the newest 3 only; the next save
// numbered 4 (a number is never handed out twice); InvalidArgument for keep < 1.
// `info` must be a class without models.
void ExpectVersionLifecycle(ModelStore& writer, ModelStore& reader, const ClassInfo& info);

}  // namespace silhouette::testing
