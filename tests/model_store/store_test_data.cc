#include "tests/model_store/store_test_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <utility>

namespace silhouette::testing {
namespace {

FeatureVector Noisy(const std::vector<double>& base, double sigma, std::mt19937* rng) {
  std::normal_distribution<double> noise(0.0, sigma);
  FeatureVector v(static_cast<int>(base.size()));
  for (size_t i = 0; i < base.size(); ++i) v(static_cast<int>(i)) = base[i] + noise(*rng);
  return v;
}

}  // namespace

const TrainedStoreModel& TrainedModel() {
  static const TrainedStoreModel* trained = [] {
    constexpr int kDims = 12;
    std::vector<double> pos_base(kDims), neg_base(kDims);
    for (int i = 0; i < kDims; ++i) {
      pos_base[i] = std::sin(0.5 * i);
      neg_base[i] = std::cos(0.9 * i) * 0.8;
    }
    std::mt19937 rng(7);
    std::vector<FeatureVector> positives, negatives;
    for (int i = 0; i < 15; ++i) positives.push_back(Noisy(pos_base, 0.15, &rng));
    for (int i = 0; i < 15; ++i) negatives.push_back(Noisy(neg_base, 0.15, &rng));

    Result<EigenCssSpace> space = EigenCssSpace::Fit(positives, EigenCssSpace::Params());
    EXPECT_TRUE(space.ok()) << space.status().ToString();
    std::vector<FeatureVector> inputs;
    std::vector<int> labels;
    for (const FeatureVector& p : positives)
      inputs.push_back(space->Project(p)), labels.push_back(1);
    for (const FeatureVector& n : negatives)
      inputs.push_back(space->Project(n)), labels.push_back(0);
    SvmClassifier::Params params;
    params.kernels = {Kernel::kLinear, Kernel::kRadial};
    params.c_values = {1.0, 10.0};
    params.radial_gamma_scales = {1.0};
    params.radial_gamma_absolute = {};
    params.cv_folds = 3;
    Result<SvmClassifier> svm = SvmClassifier::Train(inputs, labels, params);
    EXPECT_TRUE(svm.ok()) << svm.status().ToString();

    std::vector<FeatureVector> probes;
    for (int i = 0; i < 6; ++i) probes.push_back(Noisy(pos_base, 0.3, &rng));
    for (int i = 0; i < 6; ++i) probes.push_back(Noisy(neg_base, 0.3, &rng));
    return new TrainedStoreModel{DescriptorModel{.kind = DescriptorKind::kEigenCss,
                                                 .eigenspace = std::move(space).value(),
                                                 .svm = std::move(svm).value(),
                                                 .positives = 15,
                                                 .negatives = 15},
                                 std::move(probes)};
  }();
  return *trained;
}

ClassModel ModelFor(const ClassInfo& info) {
  ClassModel model;
  model.class_id = info.id;
  model.class_name = info.name;
  model.descriptors.push_back(TrainedModel().model);
  return model;
}

StoredContour MakeContour(int view, bool positive, int seed) {
  StoredContour c;
  c.view_index = view;
  c.positive = positive;
  for (int i = 0; i < 5 + seed; ++i) c.points.emplace_back(i * seed - 3, -i * 1000 + seed);
  FeatureVector f(7);
  for (int i = 0; i < f.size(); ++i) f(i) = 0.125 * i * seed - 1e-300;
  c.features[DescriptorKind::kEigenCss] = f;
  return c;
}

StereoExample MakeStereoExample(double scale, int regions) {
  StereoExample e;
  for (int r = 0; r < regions; ++r) {
    ColourDescriptor::Region region;
    region.mean = Rgb(200.5 - 50 * r, 30.25, 10 + r);
    region.palette_index = 3 + r;
    region.area_fraction = regions == 1 ? 1.0 : 0.5;
    e.colour.regions.push_back(region);
  }
  e.scale_m = scale;
  e.silhouette_scale_m = 1.25 * scale;
  e.region_silhouette_scale_m = 1.1 * scale;
  e.matches = 17;
  e.boundary = {{10, 10}, {40, 12}, {35, 50}, {12, 44}};
  return e;
}

void ExpectSameContour(const StoredContour& want, const StoredContour& got) {
  EXPECT_EQ(want.view_index, got.view_index);
  EXPECT_EQ(want.positive, got.positive);
  EXPECT_EQ(want.points, got.points);
  ASSERT_EQ(want.features.size(), got.features.size());
  for (const auto& [kind, v] : want.features) {
    ASSERT_TRUE(got.features.count(kind));
    ASSERT_EQ(v.size(), got.features.at(kind).size());
    EXPECT_TRUE(v == got.features.at(kind));
  }
}

void ExpectSameModel(const DescriptorModel& want, const DescriptorModel& got) {
  EXPECT_EQ(got.kind, want.kind);
  EXPECT_EQ(got.positives, want.positives);
  EXPECT_EQ(got.negatives, want.negatives);
  ASSERT_EQ(got.eigenspace.has_value(), want.eigenspace.has_value());
  if (want.eigenspace) {
    EXPECT_EQ(got.eigenspace->centring(), want.eigenspace->centring());
    ASSERT_EQ(got.eigenspace->basis().rows(), want.eigenspace->basis().rows());
    ASSERT_EQ(got.eigenspace->basis().cols(), want.eigenspace->basis().cols());
    EXPECT_TRUE(got.eigenspace->basis() == want.eigenspace->basis());
    EXPECT_TRUE(got.eigenspace->singular_values() == want.eigenspace->singular_values());
    EXPECT_TRUE(got.eigenspace->class_mean() == want.eigenspace->class_mean());
  }
  const SvmClassifier::Selection& a = got.svm.selection();
  const SvmClassifier::Selection& b = want.svm.selection();
  EXPECT_EQ(a.kernel, b.kernel);
  EXPECT_EQ(a.c, b.c);
  EXPECT_EQ(a.gamma, b.gamma);
  EXPECT_EQ(a.degree, b.degree);
  EXPECT_EQ(a.coef0, b.coef0);
  EXPECT_EQ(a.threshold, b.threshold);
  EXPECT_EQ(a.cv_auc, b.cv_auc);
  EXPECT_EQ(a.cv_accuracy, b.cv_accuracy);
  EXPECT_EQ(got.svm.score_sign(), want.svm.score_sign());
  EXPECT_TRUE(got.svm.feature_mean() == want.svm.feature_mean());
  EXPECT_TRUE(got.svm.feature_scale() == want.svm.feature_scale());
  for (const FeatureVector& probe : TrainedModel().probes) {
    EXPECT_EQ(got.Score(probe), want.Score(probe));
  }
}

void ExpectCalibrationRoundTrip(ModelStore& writer, ModelStore& reader, const ClassInfo& chair) {
  ClassModel calibrated = ModelFor(chair);
  calibrated.calibration = {.threshold = -1.25,
                            .target_fp_rate = 0.002,
                            .cv_fp_rate = 0.0015,
                            .expected_recall = 0.93,
                            .positives = 120,
                            .negatives = 2000};
  ASSERT_TRUE(writer.SaveModel(ModelFor(chair)).ok());  // version 1: uncalibrated
  ASSERT_EQ(*writer.SaveModel(calibrated), 2);
  Result<std::vector<ClassModel>> active = reader.LoadActiveModels();
  ASSERT_TRUE(active.ok()) << active.status().ToString();
  ASSERT_EQ(active->size(), 1u);
  const CombinedCalibration& c = (*active)[0].calibration;
  EXPECT_DOUBLE_EQ(c.threshold, -1.25);
  EXPECT_DOUBLE_EQ(c.target_fp_rate, 0.002);
  EXPECT_DOUBLE_EQ(c.cv_fp_rate, 0.0015);
  EXPECT_DOUBLE_EQ(c.expected_recall, 0.93);
  EXPECT_EQ(c.positives, 120);
  EXPECT_EQ(c.negatives, 2000);
  Result<ClassInfo> info = reader.GetClass("chair");
  ASSERT_TRUE(info.ok());
  EXPECT_DOUBLE_EQ(info->active_target_fp_rate, 0.002);
  EXPECT_DOUBLE_EQ(info->active_expected_recall, 0.93);

  ClassModel bad = ModelFor(chair);
  bad.calibration.expected_recall = 1.5;
  EXPECT_EQ(writer.SaveModel(bad).status().code(), StatusCode::kInvalidArgument);
  bad = ModelFor(chair);
  bad.calibration.threshold = NAN;
  EXPECT_EQ(writer.SaveModel(bad).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(reader.GetClass("chair")->active_version, 2);
}

namespace {

std::vector<int64_t> VersionNumbers(const std::vector<ModelVersion>& versions) {
  std::vector<int64_t> out;
  for (const ModelVersion& v : versions) out.push_back(v.model.version);
  return out;
}

std::vector<int64_t> ActiveNumbers(const std::vector<ModelVersion>& versions) {
  std::vector<int64_t> out;
  for (const ModelVersion& v : versions) {
    if (v.active) out.push_back(v.model.version);
  }
  return out;
}

}  // namespace

void ExpectVersionLifecycle(ModelStore& writer, ModelStore& reader, const ClassInfo& info) {
  Result<std::vector<ModelVersion>> versions = reader.ListVersions(info.id);
  ASSERT_TRUE(versions.ok()) << versions.status().ToString();
  EXPECT_TRUE(versions->empty());
  for (int k = 1; k <= 3; ++k) {
    ClassModel m = ModelFor(info);
    m.calibration.threshold = -0.5 * k;
    ASSERT_EQ(*writer.SaveModel(m), k);
  }
  versions = reader.ListVersions(info.id);
  ASSERT_TRUE(versions.ok()) << versions.status().ToString();
  EXPECT_EQ(VersionNumbers(*versions), (std::vector<int64_t>{1, 2, 3}));
  EXPECT_EQ(ActiveNumbers(*versions), (std::vector<int64_t>{3}));
  for (const ModelVersion& v : *versions) {
    EXPECT_EQ(v.model.class_id, info.id);
    EXPECT_EQ(v.model.class_name, info.name);
    EXPECT_DOUBLE_EQ(v.model.calibration.threshold, -0.5 * v.model.version);
    EXPECT_GT(v.created_unix_ms, 0);
    ASSERT_EQ(v.model.descriptors.size(), 1u);
    ExpectSameModel(TrainedModel().model, v.model.descriptors[0]);
  }

  // Roll back to version 1: the store serves it, and says so.
  ASSERT_TRUE(writer.ActivateVersion(info.id, 1).ok());
  Result<std::vector<ClassModel>> active = reader.LoadActiveModels();
  ASSERT_TRUE(active.ok()) << active.status().ToString();
  ASSERT_EQ(active->size(), 1u);
  EXPECT_EQ((*active)[0].version, 1);
  EXPECT_DOUBLE_EQ((*active)[0].calibration.threshold, -0.5);
  EXPECT_EQ(reader.GetClass(info.name)->active_version, 1);
  EXPECT_EQ(ActiveNumbers(*reader.ListVersions(info.id)), (std::vector<int64_t>{1}));

  // What is not stored is NotFound, and changes nothing.
  const Status missing = writer.ActivateVersion(info.id, 7);
  EXPECT_EQ(missing.code(), StatusCode::kNotFound);
  EXPECT_NE(missing.message().find("version 7"), std::string::npos) << missing.ToString();
  EXPECT_EQ(writer.ActivateVersion(info.id + 1000, 1).code(), StatusCode::kNotFound);
  EXPECT_EQ(reader.ListVersions(info.id + 1000).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(reader.GetClass(info.name)->active_version, 1);

  // Retention: the newest and the active one stay.
  const Status bad_keep = writer.PruneVersions(info.id, 0);
  EXPECT_EQ(bad_keep.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad_keep.message().find("keep_versions"), std::string::npos);
  EXPECT_EQ(writer.PruneVersions(info.id + 1000, 1).code(), StatusCode::kNotFound);
  ASSERT_TRUE(writer.PruneVersions(info.id, 1).ok());
  EXPECT_EQ(VersionNumbers(*reader.ListVersions(info.id)), (std::vector<int64_t>{1, 3}));
  EXPECT_EQ(reader.ActivateVersion(info.id, 2).code(), StatusCode::kNotFound);
  // The next training is version 4, not a second 2 or 3.
  ASSERT_EQ(*writer.SaveModel(ModelFor(info)), 4);
  ASSERT_TRUE(writer.PruneVersions(info.id, 2).ok());
  versions = reader.ListVersions(info.id);
  EXPECT_EQ(VersionNumbers(*versions), (std::vector<int64_t>{3, 4}));
  EXPECT_EQ(ActiveNumbers(*versions), (std::vector<int64_t>{4}));
  Result<std::vector<ClassModel>> after = reader.LoadActiveModels();
  ASSERT_TRUE(after.ok()) << after.status().ToString();
  ASSERT_EQ(after->size(), 1u);
  EXPECT_EQ((*after)[0].version, 4);
}

}  // namespace silhouette::testing
