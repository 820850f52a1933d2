#include "server/service_core.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <random>

#include "model_store/sqlite_store.h"
#include "silhouette/descriptors/contour_descriptors.h"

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

TEST(ServiceCoreTest, NewDescriptorTrainsFromKeptContoursAndIsStored) {
  int64_t class_id = 0;
  std::unique_ptr<SqliteStore> owned = OldStore(&class_id);
  SqliteStore* store = owned.get();
  ServiceCore core(std::move(owned), ServiceCore::Params{});

  Result<ServiceCore::TrainSummary> trained =
      core.Train("ellipse", {DescriptorKind::kGeometricHu, DescriptorKind::kZernike});
  ASSERT_TRUE(trained.ok()) << trained.status().ToString();
  ASSERT_EQ(trained->model.descriptors.size(), 2u);
  for (const DescriptorModel& d : trained->model.descriptors) {
    EXPECT_EQ(d.positives, 8) << DescriptorName(d.kind);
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

// ---- replicas sharing one store (issue 6) -----------------------------------------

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

  Result<ServiceCore::TrainSummary> trained = a.Train("ellipse", {DescriptorKind::kGeometricHu});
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
  Result<ServiceCore::TrainSummary> refused = core.Train("ellipse", {DescriptorKind::kGeometricHu});
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(refused.status().message().find("replica-c"), std::string::npos)
      << refused.status().message();
  EXPECT_EQ(core.ActiveModel(class_id), nullptr);

  ASSERT_TRUE((*other)->ReleaseTrainingLease(class_id, "replica-c").ok());
  Result<ServiceCore::TrainSummary> trained = core.Train("ellipse", {DescriptorKind::kGeometricHu});
  ASSERT_TRUE(trained.ok()) << trained.status().ToString();
  // The lease was given back at the end, so the other replica may train now.
  EXPECT_TRUE((*other)->AcquireTrainingLease(class_id, "replica-c", 60000).ok());
}

}  // namespace
}  // namespace silhouette
