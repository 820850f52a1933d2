#include "server/core/service_core.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <random>

#include "model_store/sqlite/sqlite_store.h"
#include "server/core/class_fitting.h"
#include "server/core/warm_up.h"
#include "silhouette/descriptors/contour_descriptors.h"
#include "tests/testing/scan_fixtures.h"

namespace silhouette {
namespace {

// Ellipses (the class) and five-armed stars (the background), as pixel contours.
std::vector<cv::Point> Shape(bool ellipse, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double a = 30 + 10 * u(rng), b = ellipse ? 0.5 * a : a;
  std::vector<cv::Point> out;
  for (int i = 0; i < 200; ++i) {
    const double t = 2 * CV_PI * i / 200;
    const double r = ellipse ? 1.0 : 1.0 + 0.35 * std::cos(5 * t);
    out.emplace_back(static_cast<int>(std::lround(100 + a * r * std::cos(t))),
                     static_cast<int>(std::lround(100 + b * r * std::sin(t))));
  }
  return out;
}

// A store as an older build left it: contours with their Eigen-CSS feature only.
std::unique_ptr<SqliteStore> OldStore(int64_t* class_id, const std::string& path = ":memory:") {
  auto store = SqliteStore::Open(path);
  EXPECT_TRUE(store.ok());
  Result<ClassInfo> info = (*store)->CreateClass("ellipse", "");
  EXPECT_TRUE(info.ok());
  *class_id = info->id;
  const ContourDescriptors descriptors({});
  std::mt19937_64 rng(5);
  NewExample example;
  example.source = "scan";
  for (int i = 0; i < 24; ++i) {
    StoredContour c;
    c.positive = i % 3 == 0;
    c.points = Shape(c.positive, rng);
    const std::vector<cv::Point2f> pts(c.points.begin(), c.points.end());
    c.features[DescriptorKind::kEigenCss] = *descriptors.Compute(DescriptorKind::kEigenCss, pts);
    example.contours.push_back(std::move(c));
  }
  EXPECT_TRUE((*store)->AddExamples(info->id, {example}).ok());
  return std::move(store).value();
}

// The fixture's first box (x 3..3.4, y -0.4..0.4, z -1..0.2; the second gives the
// negatives) marked by a 3D box as a front end hands it over: the marking as sent.
ServiceCore::Example BoxMarkedScan(const Eigen::Vector3d& min_m, const Eigen::Vector3d& max_m) {
  ServiceCore::Example e;
  e.scan = testing::MakeFixtureScan(testing::WallFloorTwoBoxesScene()).scan;
  e.marking = MarkedBox{min_m, max_m};
  return e;
}

TEST(ServiceCoreTest, AddExamplesResolvesTheMarkingsAndRefusesABadOneNamingIt) {
  ServiceCore core(std::move(SqliteStore::Open(":memory:")).value(), ServiceCore::Params{});
  ASSERT_TRUE(core.CreateClass("box", "").ok());
  const ServiceCore::Example good =
      BoxMarkedScan(Eigen::Vector3d(2.95, -0.45, -0.99), Eigen::Vector3d(3.45, 0.45, 0.25));
  // The second's box is inverted: refused by field, and nothing is stored.
  const ServiceCore::Example inverted =
      BoxMarkedScan(Eigen::Vector3d(3.45, -0.45, -0.99), Eigen::Vector3d(2.95, 0.45, 0.25));
  Result<ServiceCore::AddSummary> refused = core.AddExamples("box", {good, inverted});
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(refused.status().message().rfind("examples[1].scan.box: min must be below max", 0), 0u)
      << refused.status().message();
  // A bad marking is refused before the class is looked up (as a bad message is).
  EXPECT_EQ(core.AddExamples("no such class", {inverted}).status().code(),
            StatusCode::kInvalidArgument);
  ServiceCore::Example unmarked = good;
  unmarked.marking = std::monostate{};
  refused = core.AddExamples("box", {good, good, unmarked});
  EXPECT_EQ(refused.status().message().rfind("examples[2].scan: one of mask, box", 0), 0u)
      << refused.status().message();
  Result<ClassInfo> info = core.GetClass("box");
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->num_examples, 0);

  Result<ServiceCore::AddSummary> added = core.AddExamples("box", {good});
  ASSERT_TRUE(added.ok()) << added.status().ToString();
  EXPECT_EQ(added->example_ids.size(), 1u);
  EXPECT_GE(added->positives, 1);
  EXPECT_GE(added->negatives, 1);
  // A box on the floor beside the object marks only floor, which gives no contour:
  // refused by the labelling, naming the example.
  refused = core.AddExamples(
      "box", {BoxMarkedScan(Eigen::Vector3d(4.0, 0.6, -1.05), Eigen::Vector3d(5.0, 1.0, -0.95))});
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(refused.status().message().rfind("examples[0]: ", 0), 0u) << refused.status().message();
}

TEST(ServiceCoreTest, NewDescriptorTrainsFromKeptContoursAndIsStored) {
  int64_t class_id = 0;
  std::unique_ptr<SqliteStore> owned = OldStore(&class_id);
  SqliteStore* store = owned.get();
  ServiceCore core(std::move(owned), ServiceCore::Params{});

  Result<ServiceCore::TrainSummary> trained = core.Train(
      "ellipse", {.descriptors = {DescriptorKind::kGeometricHu, DescriptorKind::kZernike}});
  ASSERT_TRUE(trained.ok()) << trained.status().ToString();
  ASSERT_EQ(trained->model.descriptors.size(), 2u);
  for (const DescriptorModel& d : trained->model.descriptors) {
    // Each stored positive and its augmented variants (mirrored, cut below and above).
    const ContourAugmentationParams augment;
    const int variants = augment.mirror + static_cast<int>(augment.cuts_from_below.size() +
                                                           augment.cuts_from_above.size());
    EXPECT_EQ(d.positives, 8 * (1 + variants)) << DescriptorName(d.kind);
    EXPECT_EQ(d.negatives, 16) << DescriptorName(d.kind);
    EXPECT_GT(d.svm.selection().cv_auc, 0.95) << DescriptorName(d.kind);
  }
  // The features computed for training were kept, beside the original ones.
  Result<std::vector<StoredContour>> kept = store->LoadContours(class_id);
  ASSERT_TRUE(kept.ok());
  const ContourDescriptors descriptors({});
  for (const StoredContour& c : *kept) {
    ASSERT_EQ(c.features.size(), 3u);
    const std::vector<cv::Point2f> pts(c.points.begin(), c.points.end());
    EXPECT_TRUE(c.features.at(DescriptorKind::kZernike) ==
                *descriptors.Compute(DescriptorKind::kZernike, pts));
  }
  ASSERT_NE(core.ActiveModel(class_id), nullptr);
  EXPECT_EQ(core.ActiveModel(class_id)->version, 1);

  // By default a class gets all six descriptors: the combination c7.
  trained = core.Train("ellipse", {});
  ASSERT_TRUE(trained.ok()) << trained.status().ToString();
  EXPECT_EQ(trained->model.descriptors.size(), AllDescriptors().size());
  EXPECT_EQ(trained->model.version, 2);
}

TEST(ServiceCoreTest, TrainingKeepsTheNewestVersionsAndARollbackIsServedAtOnce) {
  int64_t class_id = 0;
  ServiceCore::Params params;
  params.keep_versions = 2;
  ServiceCore core(OldStore(&class_id), params);
  const std::vector<DescriptorKind> hu = {DescriptorKind::kGeometricHu};
  const std::vector<DescriptorKind> hu_zernike = {DescriptorKind::kGeometricHu,
                                                  DescriptorKind::kZernike};
  // Versions 1 and 3 with one descriptor, 2 with two: what is served tells them apart.
  ASSERT_TRUE(core.Train("ellipse", {.descriptors = hu}).ok());
  ASSERT_TRUE(core.Train("ellipse", {.descriptors = hu_zernike}).ok());
  Result<ServiceCore::TrainSummary> third = core.Train("ellipse", {.descriptors = hu});
  ASSERT_TRUE(third.ok()) << third.status().ToString();
  EXPECT_TRUE(third->retention.ok()) << third->retention.ToString();
  Result<std::vector<ModelVersion>> versions = core.ListVersions("ellipse");
  ASSERT_TRUE(versions.ok()) << versions.status().ToString();
  ASSERT_EQ(versions->size(), 2u);  // keep_versions: version 1 is gone
  EXPECT_EQ((*versions)[0].model.version, 2);
  EXPECT_EQ((*versions)[1].model.version, 3);
  EXPECT_TRUE((*versions)[1].active);

  Result<ClassInfo> rolled = core.ActivateVersion("ellipse", 2);
  ASSERT_TRUE(rolled.ok()) << rolled.status().ToString();
  EXPECT_EQ(rolled->active_version, 2);
  ASSERT_NE(core.ActiveModel(class_id), nullptr);
  EXPECT_EQ(core.ActiveModel(class_id)->version, 2);
  EXPECT_EQ(core.ActiveModel(class_id)->descriptors.size(), 2u);

  EXPECT_EQ(core.ActivateVersion("ellipse", 1).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(core.ActivateVersion("ellipse", 0).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(core.ActivateVersion("nope", 2).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(core.ListVersions("nope").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(core.ActiveModel(class_id)->version, 2);

  // The next training is version 4 and active: the rolled-back version 2 goes, as the
  // oldest beyond the two newest.
  ASSERT_TRUE(core.Train("ellipse", {.descriptors = hu}).ok());
  versions = core.ListVersions("ellipse");
  ASSERT_TRUE(versions.ok());
  ASSERT_EQ(versions->size(), 2u);
  EXPECT_EQ((*versions)[0].model.version, 3);
  EXPECT_EQ((*versions)[1].model.version, 4);
  EXPECT_EQ(core.ActiveModel(class_id)->version, 4);
}

TEST(ServiceCoreTest, ClientRecognitionsAreCountedPerClassAndTheWarmUpIsNot) {
  int64_t class_id = 0;
  ServiceCore core(OldStore(&class_id), ServiceCore::Params{});
  ASSERT_TRUE(core.Train("ellipse", {.descriptors = {DescriptorKind::kGeometricHu}}).ok());
  Result<int> warmed = core.WarmUp();
  ASSERT_TRUE(warmed.ok()) << warmed.status().ToString();
  EXPECT_EQ(*warmed, 1);  // the one range model; no class has stereo examples
  EXPECT_TRUE(core.Statistics().empty());

  for (int i = 0; i < 2; ++i) ASSERT_TRUE(core.Recognize(WarmUpScan(), {}, {}).ok());
  std::vector<ClassStatistics::Entry> stats = core.Statistics();
  ASSERT_EQ(stats.size(), 1u);
  EXPECT_EQ(stats[0].class_name, "ellipse");
  EXPECT_EQ(stats[0].pipeline, ClassStatistics::Pipeline::kRange);
  EXPECT_EQ(stats[0].requests, 2);
  EXPECT_GT(stats[0].total_seconds, 0);
  EXPECT_GE(stats[0].max_seconds, stats[0].total_seconds / 2);
  EXPECT_GT(stats[0].last_used_unix_ms, 0);
  EXPECT_EQ(stats[0].model_version, 1);
  // A failed recognition (an unknown class) counts for nothing.
  EXPECT_FALSE(core.Recognize(WarmUpScan(), {}, {"nope"}).ok());
  EXPECT_EQ(core.Statistics()[0].requests, 2);
  ASSERT_TRUE(core.DeleteClass("ellipse").ok());
  EXPECT_TRUE(core.Statistics().empty());
}

// A class whose positives are ellipses (or stars) and whose negatives are the other shape.
int64_t AddShapeClass(ModelStore& store, const std::string& name, bool positives_are_ellipses,
                      uint64_t seed) {
  Result<ClassInfo> info = store.CreateClass(name, "");
  EXPECT_TRUE(info.ok());
  std::mt19937_64 rng(seed);
  std::vector<NewExample> examples(4);
  for (size_t e = 0; e < examples.size(); ++e) {
    examples[e].source = "scan";
    for (int i = 0; i < 9; ++i) {
      StoredContour c;
      c.positive = i % 3 == 0;
      c.points = Shape(c.positive == positives_are_ellipses, rng);
      examples[e].contours.push_back(std::move(c));
    }
  }
  EXPECT_TRUE(store.AddExamples(info->id, examples).ok());
  return info->id;
}

TEST(ServiceCoreTest, CombinedThresholdIsCalibratedOnHeldOutMarginsUnlessAskedNot) {
  auto store = SqliteStore::Open(":memory:");
  ASSERT_TRUE(store.ok());
  AddShapeClass(**store, "ellipse", true, 3);
  ServiceCore core(std::move(store).value(), ServiceCore::Params{});
  const std::vector<DescriptorKind> two = {DescriptorKind::kGeometricHu,
                                           DescriptorKind::kBorderSignature};
  Result<ServiceCore::TrainSummary> trained = core.Train("ellipse", {.descriptors = two});
  ASSERT_TRUE(trained.ok()) << trained.status().ToString();
  const CombinedCalibration& c = trained->model.calibration;
  EXPECT_DOUBLE_EQ(c.target_fp_rate, ServiceCore::Params().calibration.target_fp_rate);
  EXPECT_EQ(c.positives, 12);
  EXPECT_EQ(c.negatives, 24);
  EXPECT_LE(c.threshold, 0.0);          // never above the paper's margin 0
  EXPECT_DOUBLE_EQ(c.cv_fp_rate, 0.0);  // 24 negatives at 0.2 %: none may pass
  EXPECT_GT(c.expected_recall, 0.9);    // the shapes are easy
  // What ClassInfo shows is what the training promised.
  Result<ClassInfo> info = core.GetClass("ellipse");
  ASSERT_TRUE(info.ok());
  EXPECT_DOUBLE_EQ(info->active_expected_recall, c.expected_recall);

  trained = core.Train("ellipse", {.descriptors = two, .target_fp_rate = 0.0});
  ASSERT_TRUE(trained.ok());
  EXPECT_DOUBLE_EQ(trained->model.calibration.threshold, 0.0);
  EXPECT_DOUBLE_EQ(trained->model.calibration.target_fp_rate, 0.0);

  EXPECT_EQ(core.Train("ellipse", {.descriptors = two, .target_fp_rate = 1.5}).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(ServiceCoreTest, OtherClassesOfTheSameKindAreNotTakenAsNegatives) {
  auto store = SqliteStore::Open(":memory:");
  ASSERT_TRUE(store.ok());
  AddShapeClass(**store, "ellipse", true, 3);
  AddShapeClass(**store, "oval", true, 4);   // another class of ellipses
  AddShapeClass(**store, "star", false, 5);  // stars: another kind
  ServiceCore core(std::move(store).value(), ServiceCore::Params{});
  const std::vector<DescriptorKind> two = {DescriptorKind::kGeometricHu,
                                           DescriptorKind::kBorderSignature};
  Result<ServiceCore::TrainSummary> trained = core.Train("oval", {.descriptors = two});
  ASSERT_TRUE(trained.ok()) << trained.status().ToString();
  ASSERT_EQ(trained->same_kind_classes.size(), 1u);
  EXPECT_EQ(trained->same_kind_classes[0].name, "ellipse");
  EXPECT_GE(trained->same_kind_classes[0].share, kSameKindShare);
  EXPECT_EQ(trained->negative_classes, std::vector<std::string>{"star"});
  // The model is still one of ellipses: the other ellipse class did not teach it
  // to reject them.
  EXPECT_EQ(trained->model.descriptors[0].negatives, 24 + 12);

  trained = core.Train(
      "oval", {.descriptors = two, .other_classes = ServiceCore::OtherClassNegatives::kAll});
  ASSERT_TRUE(trained.ok());
  EXPECT_TRUE(trained->same_kind_classes.empty());
  EXPECT_EQ(trained->negative_classes, (std::vector<std::string>{"ellipse", "star"}));
  EXPECT_EQ(trained->model.descriptors[0].negatives, 24 + 12 + 12);

  trained = core.Train(
      "oval", {.descriptors = two, .other_classes = ServiceCore::OtherClassNegatives::kNone});
  ASSERT_TRUE(trained.ok());
  EXPECT_TRUE(trained->negative_classes.empty());
  EXPECT_EQ(trained->model.descriptors[0].negatives, 24);
}

// ---- replicas sharing one store -----------------------------------------

// A store file under the temp directory, removed with its WAL files.
class SharedStoreFile {
 public:
  SharedStoreFile()
      : path_((std::filesystem::temp_directory_path() /
               ("silhouette_core_" + std::to_string(getpid()) + ".db"))
                  .string()) {
    Remove();
  }
  ~SharedStoreFile() { Remove(); }
  const std::string& path() const { return path_; }

 private:
  void Remove() {
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path_ + suffix);
  }
  std::string path_;
};

ServiceCore::Params Replica(const std::string& id) {
  ServiceCore::Params params;
  params.replica_id = id;
  return params;
}

TEST(ServiceCoreTest, ReplicaSharingTheStoreServesWhatAnotherTrainedAfterRefresh) {
  SharedStoreFile file;
  int64_t class_id = 0;
  std::unique_ptr<SqliteStore> first = OldStore(&class_id, file.path());
  Result<std::unique_ptr<SqliteStore>> second = SqliteStore::Open(file.path());
  ASSERT_TRUE(second.ok());
  ServiceCore a(std::move(first), Replica("a"));
  ServiceCore b(std::move(second).value(), Replica("b"));
  ASSERT_TRUE(a.LoadModels().ok());
  ASSERT_TRUE(b.LoadModels().ok());
  ASSERT_TRUE(b.RefreshIfChanged().ok());
  EXPECT_EQ(b.ActiveModel(class_id), nullptr);

  Result<ServiceCore::TrainSummary> trained =
      a.Train("ellipse", {.descriptors = {DescriptorKind::kGeometricHu}});
  ASSERT_TRUE(trained.ok()) << trained.status().ToString();
  EXPECT_EQ(b.ActiveModel(class_id), nullptr);  // not before b looks at the store
  ASSERT_TRUE(b.RefreshIfChanged().ok());
  std::shared_ptr<const ClassModel> served = b.ActiveModel(class_id);
  ASSERT_NE(served, nullptr);
  EXPECT_EQ(served->version, trained->model.version);
  EXPECT_EQ(served->descriptors.size(), 1u);

  ASSERT_TRUE(a.DeleteClass("ellipse").ok());
  ASSERT_TRUE(b.RefreshIfChanged().ok());
  EXPECT_EQ(b.ActiveModel(class_id), nullptr);
}

TEST(ServiceCoreTest, TrainingLeaseHeldByAnotherReplicaRefusesTraining) {
  SharedStoreFile file;
  int64_t class_id = 0;
  std::unique_ptr<SqliteStore> owned = OldStore(&class_id, file.path());
  Result<std::unique_ptr<SqliteStore>> other = SqliteStore::Open(file.path());
  ASSERT_TRUE(other.ok());
  ServiceCore core(std::move(owned), Replica("replica-b"));

  ASSERT_TRUE((*other)->AcquireTrainingLease(class_id, "replica-c", 60000).ok());
  Result<ServiceCore::TrainSummary> refused =
      core.Train("ellipse", {.descriptors = {DescriptorKind::kGeometricHu}});
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(refused.status().message().find("replica-c"), std::string::npos)
      << refused.status().message();
  EXPECT_EQ(core.ActiveModel(class_id), nullptr);

  ASSERT_TRUE((*other)->ReleaseTrainingLease(class_id, "replica-c").ok());
  Result<ServiceCore::TrainSummary> trained =
      core.Train("ellipse", {.descriptors = {DescriptorKind::kGeometricHu}});
  ASSERT_TRUE(trained.ok()) << trained.status().ToString();
  // The lease was given back at the end, so the other replica may train now.
  EXPECT_TRUE((*other)->AcquireTrainingLease(class_id, "replica-c", 60000).ok());
}

}  // namespace
}  // namespace silhouette
