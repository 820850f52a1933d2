#include "model_store/sqlite/sqlite_store.h"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <ostream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "tests/model_store/store_test_data.h"

namespace silhouette {
namespace {

namespace fs = std::filesystem;

// ---- helpers -------------------------------------------------------------------------

// A second, plain connection to a store file, to look at or damage what the store wrote.
class RawDb {
 public:
  explicit RawDb(const std::string& path) {
    EXPECT_EQ(sqlite3_open(path.c_str(), &db_), SQLITE_OK) << path;
  }
  ~RawDb() { sqlite3_close(db_); }
  RawDb(const RawDb&) = delete;
  RawDb& operator=(const RawDb&) = delete;

  // Test-only SQL text: no user data goes through here.
  void Exec(const std::string& sql) {
    char* error = nullptr;
    EXPECT_EQ(sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error), SQLITE_OK)
        << sql << ": " << (error != nullptr ? error : "");
    sqlite3_free(error);
  }
  int64_t Int(const std::string& sql) {
    return Column(sql, [](sqlite3_stmt* s) { return sqlite3_column_int64(s, 0); });
  }
  std::string Text(const std::string& sql) {
    return Column(sql, [](sqlite3_stmt* s) {
      const unsigned char* t = sqlite3_column_text(s, 0);
      return std::string(t != nullptr ? reinterpret_cast<const char*>(t) : "");
    });
  }

 private:
  template <typename F>
  auto Column(const std::string& sql, F read) -> decltype(read(nullptr)) {
    sqlite3_stmt* stmt = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK) << sql;
    decltype(read(nullptr)) value{};
    if (stmt != nullptr && sqlite3_step(stmt) == SQLITE_ROW) {
      value = read(stmt);
    } else {
      ADD_FAILURE() << "no row from " << sql;
    }
    sqlite3_finalize(stmt);
    return value;
  }
  sqlite3* db_ = nullptr;
};

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void RemoveStoreFiles(const std::string& path) {
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(path + suffix);
}

// A unique file under the temp directory, removed (with WAL files) before and after.
class TempStorePath {
 public:
  TempStorePath() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "_" + info->name();
    for (char& c : name) {
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    }
    path_ = (fs::temp_directory_path() /
             ("silhouette_store_" + std::to_string(getpid()) + "_" + name + ".db"))
                .string();
    RemoveStoreFiles(path_);
  }
  ~TempStorePath() { RemoveStoreFiles(path_); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

std::unique_ptr<SqliteStore> MustOpen(const std::string& path,
                                      const SqliteStore::Params& params = {}) {
  Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Open(path, params);
  EXPECT_TRUE(store.ok()) << store.status().ToString();
  return store.ok() ? std::move(store).value() : nullptr;
}

// The data every store's tests store (store_test_data.h).
using testing::ExpectCalibrationRoundTrip;
using testing::ExpectSameContour;
using testing::ExpectVersionLifecycle;
using testing::MakeStereoExample;
using testing::ModelFor;
using testing::TrainedModel;
StoredContour Contour(int view, bool positive, int seed) {
  return testing::MakeContour(view, positive, seed);
}

// ---- tests on both back ends -----------------------------------------------------------

enum class Backend { kMemory, kFile };
void PrintTo(Backend b, std::ostream* os) { *os << (b == Backend::kMemory ? ":memory:" : "file"); }

class StoreTest : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override {
    path_ = GetParam() == Backend::kMemory ? ":memory:" : temp_.path();
    store_ = MustOpen(path_);
    ASSERT_NE(store_, nullptr);
  }
  bool file() const { return GetParam() == Backend::kFile; }
  ClassInfo MustCreate(const std::string& name) {
    Result<ClassInfo> info = store_->CreateClass(name, "a " + name);
    EXPECT_TRUE(info.ok()) << info.status().ToString();
    return info.ok() ? *info : ClassInfo{};
  }

  TempStorePath temp_;
  std::string path_;
  std::unique_ptr<SqliteStore> store_;
};

TEST_P(StoreTest, CreateListGetDelete) {
  const ClassInfo table = MustCreate("table");
  const ClassInfo chair = MustCreate("chair");
  EXPECT_NE(table.id, chair.id);
  EXPECT_EQ(chair.description, "a chair");
  EXPECT_GT(chair.created_unix_ms, 0);
  EXPECT_EQ(chair.active_version, 0);
  EXPECT_EQ(chair.num_examples, 0);

  Result<std::vector<ClassInfo>> all = store_->ListClasses();
  ASSERT_TRUE(all.ok());
  ASSERT_EQ(all->size(), 2u);
  EXPECT_EQ((*all)[0].name, "chair");  // by name
  EXPECT_EQ((*all)[1].name, "table");

  Result<ClassInfo> got = store_->GetClass("table");
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->id, table.id);
  EXPECT_EQ(got->created_unix_ms, table.created_unix_ms);

  ASSERT_TRUE(store_->DeleteClass("chair").ok());
  EXPECT_EQ(store_->GetClass("chair").status().code(), StatusCode::kNotFound);
  all = store_->ListClasses();
  ASSERT_TRUE(all.ok());
  ASSERT_EQ(all->size(), 1u);
  EXPECT_EQ((*all)[0].name, "table");
}

TEST_P(StoreTest, DuplicateNameIsAlreadyExists) {
  MustCreate("chair");
  Result<ClassInfo> again = store_->CreateClass("chair", "other");
  EXPECT_EQ(again.status().code(), StatusCode::kAlreadyExists);
  EXPECT_NE(again.status().message().find("class.name"), std::string::npos);
  Result<ClassInfo> kept = store_->GetClass("chair");
  ASSERT_TRUE(kept.ok());
  EXPECT_EQ(kept->description, "a chair");
}

TEST_P(StoreTest, UnknownIsNotFound) {
  const ClassInfo chair = MustCreate("chair");
  const int64_t unknown = chair.id + 1000;
  EXPECT_EQ(store_->GetClass("sofa").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->DeleteClass("sofa").code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->AddExamples(unknown, {}).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->LoadContours(unknown).status().code(), StatusCode::kNotFound);
  ClassModel model = ModelFor(chair);
  model.class_id = unknown;
  model.class_name = "";
  EXPECT_EQ(store_->SaveModel(model).status().code(), StatusCode::kNotFound);
}

TEST_P(StoreTest, BadNamesAreInvalidArgument) {
  for (const std::string& name : {std::string(), std::string(129, 'x'), std::string("a\nb")}) {
    Result<ClassInfo> r = store_->CreateClass(name, "");
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(r.status().message().rfind("class.name: ", 0), 0u) << r.status().message();
  }
  EXPECT_TRUE(store_->CreateClass(std::string(128, 'x'), "").ok());
  Result<std::vector<ClassInfo>> all = store_->ListClasses();
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 1u);
}

TEST_P(StoreTest, AddExamplesRoundTrip) {
  const ClassInfo chair = MustCreate("chair");
  const ClassInfo other = MustCreate("other");
  std::vector<NewExample> examples(2);
  examples[0].source = "scan";
  examples[0].contours = {Contour(0, true, 1), Contour(0, false, 2), Contour(1, false, 3)};
  examples[1].source = "silhouette";
  examples[1].contours = {Contour(2, true, 4)};
  examples[1].contours[0].features.clear();  // a contour without features yet
  Result<std::vector<int64_t>> ids = store_->AddExamples(chair.id, examples);
  ASSERT_TRUE(ids.ok()) << ids.status().ToString();
  ASSERT_EQ(ids->size(), 2u);
  EXPECT_LT((*ids)[0], (*ids)[1]);
  ASSERT_TRUE(store_->AddExamples(other.id, {examples[1]}).ok());

  Result<std::vector<StoredContour>> back = store_->LoadContours(chair.id);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->size(), 4u);
  for (int i = 0; i < 3; ++i) ExpectSameContour(examples[0].contours[i], (*back)[i]);
  ExpectSameContour(examples[1].contours[0], (*back)[3]);
  // Each contour knows its example, so training can keep one scan's views together.
  for (int i = 0; i < 3; ++i) EXPECT_EQ((*back)[i].example_id, (*ids)[0]);
  EXPECT_EQ((*back)[3].example_id, (*ids)[1]);

  Result<ClassInfo> info = store_->GetClass("chair");
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->num_examples, 2);
  EXPECT_EQ(info->num_positive_contours, 2);
  EXPECT_EQ(info->num_negative_contours, 2);
}

TEST_P(StoreTest, AddFeaturesKeepsNewDescriptorsOfStoredContours) {
  const ClassInfo chair = MustCreate("chair");
  std::vector<NewExample> examples(1);
  examples[0].source = "scan";
  examples[0].contours = {Contour(0, true, 1), Contour(0, false, 2)};
  ASSERT_TRUE(store_->AddExamples(chair.id, examples).ok());
  Result<std::vector<StoredContour>> stored = store_->LoadContours(chair.id);
  ASSERT_TRUE(stored.ok());
  ASSERT_EQ(stored->size(), 2u);
  const int64_t first = (*stored)[0].id, second = (*stored)[1].id;
  EXPECT_GT(first, 0);
  EXPECT_NE(first, second);

  const FeatureVector hu = FeatureVector::LinSpaced(13, -1, 1);
  // The eigen_css vector is already stored: DO NOTHING keeps it, whatever is sent.
  const FeatureVector other = FeatureVector::Constant(200, 7.0);
  ASSERT_TRUE(store_
                  ->AddFeatures({{first, DescriptorKind::kGeometricHu, hu},
                                 {second, DescriptorKind::kGeometricHu, 2 * hu},
                                 {first, DescriptorKind::kEigenCss, other}})
                  .ok());
  Result<std::vector<StoredContour>> back = store_->LoadContours(chair.id);
  ASSERT_TRUE(back.ok());
  EXPECT_TRUE((*back)[0].features.at(DescriptorKind::kGeometricHu) == hu);
  EXPECT_TRUE((*back)[1].features.at(DescriptorKind::kGeometricHu) == 2 * hu);
  EXPECT_TRUE((*back)[0].features.at(DescriptorKind::kEigenCss) ==
              examples[0].contours[0].features.at(DescriptorKind::kEigenCss));

  // Refusals change nothing: one bad entry refuses the whole call.
  FeatureVector nan = hu;
  nan[3] = std::nan("");
  EXPECT_EQ(store_
                ->AddFeatures({{first, DescriptorKind::kZernike, FeatureVector::Ones(42)},
                               {second, DescriptorKind::kZernike, nan}})
                .code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(store_
                ->AddFeatures({{first, DescriptorKind::kZernike, FeatureVector::Ones(42)},
                               {second + 1000, DescriptorKind::kZernike, FeatureVector::Ones(42)}})
                .code(),
            StatusCode::kNotFound);
  EXPECT_EQ(store_->AddFeatures({{first, static_cast<DescriptorKind>(99), hu}}).code(),
            StatusCode::kInvalidArgument);
  back = store_->LoadContours(chair.id);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ((*back)[0].features.count(DescriptorKind::kZernike), 0u);
  EXPECT_TRUE(store_->AddFeatures({}).ok());
}

TEST_P(StoreTest, InvalidExamplesAddNothing) {
  const ClassInfo chair = MustCreate("chair");
  std::vector<NewExample> examples(2);
  examples[0].source = "scan";
  examples[0].contours = {Contour(0, true, 1)};
  examples[1].source = "scan";
  examples[1].contours = {Contour(0, true, 2)};
  examples[1].contours[0].features[DescriptorKind::kEigenCss](0) = std::nan("");
  Result<std::vector<int64_t>> ids = store_->AddExamples(chair.id, examples);
  EXPECT_EQ(ids.status().code(), StatusCode::kInvalidArgument);
  Result<ClassInfo> info = store_->GetClass("chair");
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->num_examples, 0);
}

TEST_P(StoreTest, SaveModelTwiceMakesVersionTwoActive) {
  const ClassInfo chair = MustCreate("chair");
  const ClassInfo table = MustCreate("table");
  Result<int64_t> v1 = store_->SaveModel(ModelFor(chair));
  ASSERT_TRUE(v1.ok()) << v1.status().ToString();
  EXPECT_EQ(*v1, 1);
  Result<int64_t> v2 = store_->SaveModel(ModelFor(chair));
  ASSERT_TRUE(v2.ok()) << v2.status().ToString();
  EXPECT_EQ(*v2, 2);

  Result<std::vector<ClassModel>> active = store_->LoadActiveModels();
  ASSERT_TRUE(active.ok()) << active.status().ToString();
  ASSERT_EQ(active->size(), 1u);  // the table was never trained
  EXPECT_EQ((*active)[0].class_id, chair.id);
  EXPECT_EQ((*active)[0].class_name, "chair");
  EXPECT_EQ((*active)[0].version, 2);
  ASSERT_EQ((*active)[0].descriptors.size(), 1u);

  Result<ClassInfo> info = store_->GetClass("chair");
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->active_version, 2);
  EXPECT_DOUBLE_EQ(info->active_cv_auc, TrainedModel().model.svm.selection().cv_auc);
  EXPECT_EQ(store_->GetClass("table")->active_version, 0);
  if (file()) {
    RawDb raw(path_);
    EXPECT_EQ(raw.Int("SELECT count(*) FROM models"), 2);
    EXPECT_EQ(raw.Int("SELECT count(*) FROM eigenspaces"), 2);
  }
}

TEST_P(StoreTest, ModelCalibrationRoundTripsAndIsShownInClassInfo) {
  const ClassInfo chair = MustCreate("chair");
  ExpectCalibrationRoundTrip(*store_, *store_, chair);
}

TEST_P(StoreTest, VersionsAreListedActivatedAndPruned) {
  const ClassInfo chair = MustCreate("chair");
  ExpectVersionLifecycle(*store_, *store_, chair);
}

TEST_P(StoreTest, SaveModelRejectsBadModels) {
  const ClassInfo chair = MustCreate("chair");
  ClassModel twice = ModelFor(chair);
  twice.descriptors.push_back(TrainedModel().model);
  EXPECT_EQ(store_->SaveModel(twice).status().code(), StatusCode::kInvalidArgument);
  ClassModel misnamed = ModelFor(chair);
  misnamed.class_name = "table";
  EXPECT_EQ(store_->SaveModel(misnamed).status().code(), StatusCode::kInvalidArgument);
  ClassModel empty = ModelFor(chair);
  empty.descriptors.clear();
  EXPECT_EQ(store_->SaveModel(empty).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(store_->GetClass("chair")->active_version, 0);
}

TEST_P(StoreTest, TrainedModelRoundTrip) {
  const ClassInfo chair = MustCreate("chair");
  ASSERT_TRUE(store_->SaveModel(ModelFor(chair)).ok());
  if (file()) {  // read it back through a fresh connection
    store_.reset();
    store_ = MustOpen(path_);
    ASSERT_NE(store_, nullptr);
  }
  Result<std::vector<ClassModel>> active = store_->LoadActiveModels();
  ASSERT_TRUE(active.ok()) << active.status().ToString();
  ASSERT_EQ(active->size(), 1u);
  ASSERT_EQ((*active)[0].descriptors.size(), 1u);
  const DescriptorModel& want = TrainedModel().model;
  const DescriptorModel& got = (*active)[0].descriptors[0];
  EXPECT_EQ(got.kind, want.kind);
  EXPECT_EQ(got.positives, want.positives);
  EXPECT_EQ(got.negatives, want.negatives);
  ASSERT_TRUE(got.eigenspace.has_value());
  EXPECT_EQ(got.eigenspace->centring(), want.eigenspace->centring());
  ASSERT_EQ(got.eigenspace->basis().rows(), want.eigenspace->basis().rows());
  ASSERT_EQ(got.eigenspace->basis().cols(), want.eigenspace->basis().cols());
  EXPECT_TRUE(got.eigenspace->basis() == want.eigenspace->basis());
  EXPECT_TRUE(got.eigenspace->singular_values() == want.eigenspace->singular_values());
  EXPECT_TRUE(got.eigenspace->class_mean() == want.eigenspace->class_mean());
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
  int decided_positive = 0;
  for (const FeatureVector& probe : TrainedModel().probes) {
    EXPECT_EQ(got.Score(probe), want.Score(probe));
    decided_positive += got.svm.Decide(got.ClassifierInput(probe)) ? 1 : 0;
  }
  // The model is not degenerate: it tells the two clouds apart on some probes.
  EXPECT_GT(decided_positive, 0);
  EXPECT_LT(decided_positive, static_cast<int>(TrainedModel().probes.size()));
}

TEST_P(StoreTest, FailedSaveForDeletedClassChangesNothing) {
  const ClassInfo chair = MustCreate("chair");
  const ClassInfo table = MustCreate("table");
  ASSERT_TRUE(store_->SaveModel(ModelFor(table)).ok());
  ASSERT_TRUE(store_->DeleteClass("chair").ok());
  EXPECT_EQ(store_->SaveModel(ModelFor(chair)).status().code(), StatusCode::kNotFound);
  Result<std::vector<ClassModel>> active = store_->LoadActiveModels();
  ASSERT_TRUE(active.ok());
  ASSERT_EQ(active->size(), 1u);
  EXPECT_EQ((*active)[0].class_name, "table");
  EXPECT_EQ((*active)[0].version, 1);
}

TEST_P(StoreTest, IntegrityCheckPasses) {
  const ClassInfo chair = MustCreate("chair");
  NewExample e;
  e.source = "scan";
  e.contours = {Contour(0, true, 1)};
  ASSERT_TRUE(store_->AddExamples(chair.id, {e}).ok());
  ASSERT_TRUE(store_->SaveModel(ModelFor(chair)).ok());
  ASSERT_TRUE(store_->DeleteClass("chair").ok());
  MustCreate("table");
  const Status integrity = store_->CheckIntegrity();
  EXPECT_TRUE(integrity.ok()) << integrity.ToString();
}

TEST_P(StoreTest, ConcurrentReadersAndWriters) {
  constexpr int kWriters = 2;
  constexpr int kClassesPerWriter = 8;
  // On a file the second writer uses a connection of its own (as another process
  // would); the busy timeout orders the two writers.
  std::unique_ptr<SqliteStore> second = file() ? MustOpen(path_) : nullptr;
  std::atomic<int> writers_left{kWriters};
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (int w = 0; w < kWriters; ++w) {
    threads.emplace_back([&, w] {
      SqliteStore* store = (w == 1 && second) ? second.get() : store_.get();
      for (int i = 0; i < kClassesPerWriter; ++i) {
        Result<ClassInfo> info =
            store->CreateClass("w" + std::to_string(w) + "_" + std::to_string(i), "");
        if (!info.ok()) {
          ++failures;
          ADD_FAILURE() << info.status().ToString();
          continue;
        }
        NewExample e;
        e.source = "scan";
        e.contours = {Contour(0, true, i + 1), Contour(0, false, i + 2)};
        if (!store->AddExamples(info->id, {e}).ok()) ++failures;
        if (!store->SaveModel(ModelFor(*info)).ok()) ++failures;
      }
      --writers_left;
    });
  }
  for (int r = 0; r < 2; ++r) {
    threads.emplace_back([&] {
      do {
        Result<std::vector<ClassInfo>> classes = store_->ListClasses();
        if (!classes.ok()) {
          ++failures;
          ADD_FAILURE() << classes.status().ToString();
          continue;
        }
        for (const ClassInfo& c : *classes) {
          // An example is added whole: both contours or none.
          if (c.num_positive_contours != c.num_negative_contours) ++failures;
        }
        Result<std::vector<ClassModel>> models = store_->LoadActiveModels();
        if (!models.ok()) {
          ++failures;
          ADD_FAILURE() << models.status().ToString();
          continue;
        }
        for (const ClassModel& m : *models) {
          if (m.version != 1 || m.descriptors.size() != 1) ++failures;
        }
      } while (writers_left.load() > 0);
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(failures.load(), 0);
  Result<std::vector<ClassInfo>> classes = store_->ListClasses();
  ASSERT_TRUE(classes.ok());
  EXPECT_EQ(classes->size(), static_cast<size_t>(kWriters * kClassesPerWriter));
  for (const ClassInfo& c : *classes) {
    EXPECT_EQ(c.num_examples, 1) << c.name;
    EXPECT_EQ(c.active_version, 1) << c.name;
  }
  Result<std::vector<ClassModel>> models = store_->LoadActiveModels();
  ASSERT_TRUE(models.ok());
  EXPECT_EQ(models->size(), static_cast<size_t>(kWriters * kClassesPerWriter));
  EXPECT_TRUE(store_->CheckIntegrity().ok());
}

TEST_P(StoreTest, StereoExamplesRoundTripBesideRangeExamples) {
  const ClassInfo cup = MustCreate("cup");
  const ClassInfo chair = MustCreate("chair");
  MustCreate("lamp");  // no stereo examples: not a stereo signature
  Result<std::vector<int64_t>> ids =
      store_->AddStereoExamples(cup.id, {MakeStereoExample(0.12, 2), MakeStereoExample(0.125, 1)});
  ASSERT_TRUE(ids.ok()) << ids.status().ToString();
  EXPECT_EQ(ids->size(), 2u);
  ASSERT_TRUE(store_->AddStereoExamples(chair.id, {MakeStereoExample(0.9, 1)}).ok());
  std::vector<NewExample> range(1);
  range[0].source = "scan";
  range[0].contours = {Contour(0, true, 1)};
  ASSERT_TRUE(store_->AddExamples(cup.id, range).ok());

  Result<std::vector<StereoSignature>> sigs = store_->LoadStereoSignatures();
  ASSERT_TRUE(sigs.ok()) << sigs.status().ToString();
  ASSERT_EQ(sigs->size(), 2u);
  const StereoSignature& c = (*sigs)[0];
  EXPECT_EQ(c.class_id, cup.id);
  EXPECT_EQ(c.class_name, "cup");
  ASSERT_EQ(c.examples.size(), 2u);
  const StereoExample want = MakeStereoExample(0.12, 2);
  ASSERT_EQ(c.examples[0].colour.regions.size(), 2u);
  for (int r = 0; r < 2; ++r) {
    EXPECT_EQ(c.examples[0].colour.regions[r].mean, want.colour.regions[r].mean);
    EXPECT_EQ(c.examples[0].colour.regions[r].palette_index, want.colour.regions[r].palette_index);
    EXPECT_EQ(c.examples[0].colour.regions[r].area_fraction, want.colour.regions[r].area_fraction);
  }
  EXPECT_EQ(c.examples[0].scale_m, 0.12);
  EXPECT_EQ(c.examples[0].silhouette_scale_m, 1.25 * 0.12);
  EXPECT_EQ(c.examples[0].region_silhouette_scale_m, 1.1 * 0.12);
  EXPECT_EQ(c.examples[0].matches, 17);
  EXPECT_EQ(c.examples[0].boundary, want.boundary);
  EXPECT_EQ(c.examples[1].colour.regions.size(), 1u);
  EXPECT_EQ((*sigs)[1].class_name, "chair");

  Result<ClassInfo> info = store_->GetClass("cup");
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->num_stereo_examples, 2);
  EXPECT_EQ(info->num_examples, 1);  // the range example

  ASSERT_TRUE(store_->DeleteClass("cup").ok());
  sigs = store_->LoadStereoSignatures();
  ASSERT_TRUE(sigs.ok());
  ASSERT_EQ(sigs->size(), 1u);
  EXPECT_EQ((*sigs)[0].class_name, "chair");
}

TEST_P(StoreTest, BadStereoExamplesAreRefusedAndNothingIsStored) {
  const ClassInfo cup = MustCreate("cup");
  ASSERT_TRUE(store_->AddStereoExamples(cup.id, {MakeStereoExample(0.1, 1)}).ok());
  auto code_of = [&](StereoExample bad) {
    return store_->AddStereoExamples(cup.id, {MakeStereoExample(0.2, 1), bad}).status();
  };
  StereoExample three = MakeStereoExample(0.1, 2);
  three.colour.regions.push_back(three.colour.regions[0]);
  StereoExample none = MakeStereoExample(0.1, 1);
  none.colour.regions.clear();
  StereoExample bright = MakeStereoExample(0.1, 1);
  bright.colour.regions[0].mean(1) = 300;
  StereoExample nan_scale = MakeStereoExample(std::nan(""), 1);
  StereoExample zero_scale = MakeStereoExample(0, 1);
  StereoExample short_boundary = MakeStereoExample(0.1, 1);
  short_boundary.boundary.resize(2);
  StereoExample negative_silhouette = MakeStereoExample(0.1, 1);
  negative_silhouette.silhouette_scale_m = -0.2;
  StereoExample infinite_region = MakeStereoExample(0.1, 1);
  infinite_region.region_silhouette_scale_m = std::numeric_limits<double>::infinity();
  for (const auto& [bad, field] : std::vector<std::pair<StereoExample, std::string>>{
           {three, "colour.regions"},
           {none, "colour.regions"},
           {bright, ".mean"},
           {nan_scale, "scale_m"},
           {zero_scale, "neither scale_m nor silhouette_scale_m"},
           {negative_silhouette, "silhouette_scale_m"},
           {infinite_region, "region_silhouette_scale_m"},
           {short_boundary, "boundary"}}) {
    const Status st = code_of(bad);
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument) << field;
    EXPECT_NE(st.message().find("stereo_examples[1]"), std::string::npos) << st.message();
    EXPECT_NE(st.message().find(field), std::string::npos) << st.message();
  }
  EXPECT_EQ(store_->AddStereoExamples(cup.id + 100, {MakeStereoExample(0.1, 1)}).status().code(),
            StatusCode::kNotFound);
  Result<std::vector<StereoSignature>> sigs = store_->LoadStereoSignatures();
  ASSERT_TRUE(sigs.ok());
  ASSERT_EQ(sigs->size(), 1u);
  EXPECT_EQ((*sigs)[0].examples.size(), 1u);  // only the first, good call's
}

INSTANTIATE_TEST_SUITE_P(Backends, StoreTest, ::testing::Values(Backend::kMemory, Backend::kFile),
                         [](const ::testing::TestParamInfo<Backend>& info) {
                           return info.param == Backend::kMemory ? "Memory" : "File";
                         });

// ---- file-only tests: the file itself, other connections -------------------------------

class FileStoreTest : public ::testing::Test {
 protected:
  std::string path() const { return temp_.path(); }
  TempStorePath temp_;
};

TEST_F(FileStoreTest, FreshStoreIsWalWithSchemaVersion) {
  {
    Result<std::unique_ptr<ModelStore>> store = OpenSqliteStore(path());
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    ASSERT_TRUE((*store)->CreateClass("chair", "").ok());
  }
  RawDb raw(path());
  EXPECT_EQ(raw.Text("PRAGMA journal_mode"), "wal");
  EXPECT_EQ(raw.Int("PRAGMA user_version"), SqliteStore::kSchemaVersion);
  EXPECT_EQ(raw.Int("PRAGMA application_id"), 1397312584);
  EXPECT_EQ(raw.Text("PRAGMA integrity_check"), "ok");
  EXPECT_EQ(raw.Int("SELECT count(*) FROM classes"), 1);
}

TEST_F(FileStoreTest, ReopenIsIdempotent) {
  int64_t chair_id = 0;
  {
    auto store = MustOpen(path());
    ASSERT_NE(store, nullptr);
    chair_id = store->CreateClass("chair", "")->id;
  }
  std::string schema_before;
  {
    RawDb raw(path());
    schema_before = raw.Text("SELECT group_concat(sql, ';') FROM sqlite_schema");
  }
  for (int i = 0; i < 3; ++i) {
    auto store = MustOpen(path());
    ASSERT_NE(store, nullptr);
    Result<ClassInfo> chair = store->GetClass("chair");
    ASSERT_TRUE(chair.ok());
    EXPECT_EQ(chair->id, chair_id);
  }
  RawDb raw(path());
  EXPECT_EQ(raw.Text("SELECT group_concat(sql, ';') FROM sqlite_schema"), schema_before);
  EXPECT_EQ(raw.Int("PRAGMA user_version"), SqliteStore::kSchemaVersion);
}

TEST_F(FileStoreTest, MigratesAnEmptyDatabase) {
  {
    RawDb raw(path());
    raw.Exec("PRAGMA user_version = 0");
  }  // creates the file
  auto store = MustOpen(path());
  ASSERT_NE(store, nullptr);
  EXPECT_TRUE(store->CreateClass("chair", "").ok());
}

// A store written before stereo examples existed (schema 1) opens, migrates, and keeps
// Takes a current store back to schema 3 (before the change counter and the leases).
// Takes a current store back to schema 5: without the stereo examples' region scale.
void DropSchemaSixColumns(RawDb* raw) {
  raw->Exec("ALTER TABLE stereo_examples DROP COLUMN region_silhouette_scale_m");
}

// ... and to schema 4: without the models' calibration columns.
void DropSchemaFiveColumns(RawDb* raw) {
  DropSchemaSixColumns(raw);
  for (const char* column :
       {"calibration_threshold", "calibration_target_fp_rate", "calibration_cv_fp_rate",
        "calibration_expected_recall", "calibration_positives", "calibration_negatives"}) {
    raw->Exec(std::string("ALTER TABLE models DROP COLUMN ") + column);
  }
}

// ... and to schema 3: without leases and the change generation.
void DropSchemaFourTables(RawDb* raw) {
  DropSchemaFiveColumns(raw);
  raw->Exec("DROP TABLE store_generation");
  raw->Exec("DROP TABLE training_leases");
}

// its classes and examples.
TEST_F(FileStoreTest, MigratesASchemaOneStoreKeepingItsData) {
  int64_t chair_id = 0;
  {
    auto store = MustOpen(path());
    ASSERT_NE(store, nullptr);
    chair_id = store->CreateClass("chair", "old")->id;
    std::vector<NewExample> examples(1);
    examples[0].source = "scan";
    examples[0].contours = {Contour(0, true, 1)};
    ASSERT_TRUE(store->AddExamples(chair_id, examples).ok());
  }
  {
    RawDb raw(path());
    DropSchemaFourTables(&raw);
    raw.Exec("DROP TABLE stereo_examples");
    raw.Exec("PRAGMA user_version = 1");
  }
  auto store = MustOpen(path());
  ASSERT_NE(store, nullptr);
  Result<ClassInfo> chair = store->GetClass("chair");
  ASSERT_TRUE(chair.ok()) << chair.status().ToString();
  EXPECT_EQ(chair->id, chair_id);
  EXPECT_EQ(chair->num_examples, 1);
  EXPECT_EQ(chair->num_stereo_examples, 0);
  EXPECT_TRUE(store->AddStereoExamples(chair_id, {MakeStereoExample(0.8, 1)}).ok());
  RawDb raw(path());
  EXPECT_EQ(raw.Int("PRAGMA user_version"), SqliteStore::kSchemaVersion);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM stereo_examples"), 1);
}

// A smooth object's pair gives no D (too few curve features) but a silhouette scale: it
// is stored, and comes back with D 0.
TEST_P(StoreTest, StereoExampleWithOnlyASilhouetteScaleIsStored) {
  const ClassInfo bottle = MustCreate("bottle");
  StereoExample e = MakeStereoExample(0, 1);
  e.silhouette_scale_m = 0.3;
  e.matches = 0;
  ASSERT_TRUE(store_->AddStereoExamples(bottle.id, {e}).ok());
  Result<std::vector<StereoSignature>> sigs = store_->LoadStereoSignatures();
  ASSERT_TRUE(sigs.ok()) << sigs.status().ToString();
  ASSERT_EQ(sigs->size(), 1u);
  ASSERT_EQ((*sigs)[0].examples.size(), 1u);
  EXPECT_EQ((*sigs)[0].examples[0].scale_m, 0);
  EXPECT_EQ((*sigs)[0].examples[0].silhouette_scale_m, 0.3);
}

// A store written before the silhouette scale (schema 2) migrates: its stereo rows keep
// their ids and D, with silhouette scale 0, and D-less rows are accepted afterwards.
TEST_F(FileStoreTest, MigratesASchemaTwoStoreKeepingItsStereoRows) {
  int64_t cup_id = 0, row_id = 0;
  {
    auto store = MustOpen(path());
    ASSERT_NE(store, nullptr);
    cup_id = store->CreateClass("cup", "")->id;
    row_id = store->AddStereoExamples(cup_id, {MakeStereoExample(0.12, 1)})->front();
  }
  {
    // Back to the schema-2 table, as version 2 wrote it.
    RawDb raw(path());
    DropSchemaFourTables(&raw);
    raw.Exec("ALTER TABLE stereo_examples RENAME TO new_rows");
    raw.Exec(
        "CREATE TABLE stereo_examples (id INTEGER PRIMARY KEY, class_id INTEGER NOT NULL "
        "REFERENCES classes (id) ON DELETE CASCADE, colours BLOB NOT NULL, scale_m REAL NOT NULL "
        "CHECK (scale_m > 0), matches INTEGER NOT NULL CHECK (matches >= 0), boundary BLOB NOT "
        "NULL, created_unix_ms INTEGER NOT NULL) STRICT");
    raw.Exec(
        "INSERT INTO stereo_examples SELECT id, class_id, colours, scale_m, matches, boundary, "
        "created_unix_ms FROM new_rows");
    raw.Exec("DROP TABLE new_rows");
    raw.Exec("PRAGMA user_version = 2");
  }
  auto store = MustOpen(path());
  ASSERT_NE(store, nullptr);
  Result<std::vector<StereoSignature>> sigs = store->LoadStereoSignatures();
  ASSERT_TRUE(sigs.ok()) << sigs.status().ToString();
  ASSERT_EQ(sigs->size(), 1u);
  ASSERT_EQ((*sigs)[0].examples.size(), 1u);
  EXPECT_EQ((*sigs)[0].examples[0].scale_m, 0.12);
  EXPECT_EQ((*sigs)[0].examples[0].silhouette_scale_m, 0);
  StereoExample smooth = MakeStereoExample(0, 1);
  smooth.silhouette_scale_m = 0.3;
  Result<std::vector<int64_t>> ids = store->AddStereoExamples(cup_id, {smooth});
  ASSERT_TRUE(ids.ok()) << ids.status().ToString();
  EXPECT_GT(ids->front(), row_id);
  EXPECT_TRUE(store->CheckIntegrity().ok());
  RawDb raw(path());
  EXPECT_EQ(raw.Int("PRAGMA user_version"), SqliteStore::kSchemaVersion);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM stereo_examples WHERE id = " + std::to_string(row_id)),
            1);
}

TEST_F(FileStoreTest, CorruptStereoRowIsDataLossNamingTheRow) {
  {
    auto store = MustOpen(path());
    ASSERT_NE(store, nullptr);
    const int64_t id = store->CreateClass("cup", "")->id;
    ASSERT_TRUE(store->AddStereoExamples(id, {MakeStereoExample(0.1, 1)}).ok());
  }
  {
    RawDb raw(path());
    raw.Exec("UPDATE stereo_examples SET colours = x'0011'");
  }
  auto store = MustOpen(path());
  ASSERT_NE(store, nullptr);
  Result<std::vector<StereoSignature>> sigs = store->LoadStereoSignatures();
  EXPECT_EQ(sigs.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(sigs.status().message().find("stereo_examples row 1"), std::string::npos)
      << sigs.status().message();
}

TEST_F(FileStoreTest, FutureSchemaIsRefusedAndUntouched) {
  {
    auto store = MustOpen(path());
    ASSERT_NE(store, nullptr);
    ASSERT_TRUE(store->CreateClass("chair", "").ok());
  }
  const int64_t future = SqliteStore::kSchemaVersion + 1;
  {
    RawDb raw(path());
    raw.Exec("PRAGMA user_version = " + std::to_string(future));
  }
  const std::string before = ReadBytes(path());
  ASSERT_FALSE(before.empty());

  Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Open(path());
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(store.status().message().find(path()), std::string::npos);
  EXPECT_NE(store.status().message().find(std::to_string(future)), std::string::npos);
  EXPECT_EQ(ReadBytes(path()), before);
  RawDb raw(path());
  EXPECT_EQ(raw.Int("PRAGMA user_version"), future);
}

TEST_F(FileStoreTest, AnotherProgramsDatabaseIsRefusedAndUntouched) {
  {
    RawDb raw(path());
    raw.Exec("CREATE TABLE notes (id INTEGER PRIMARY KEY, text TEXT)");
  }
  const std::string before = ReadBytes(path());
  Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Open(path());
  EXPECT_EQ(store.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(ReadBytes(path()), before);
  RawDb raw(path());
  EXPECT_EQ(raw.Text("PRAGMA journal_mode"), "delete");
}

TEST_F(FileStoreTest, GarbageFileIsDataLoss) {
  {
    std::ofstream out(path(), std::ios::binary);
    out << std::string(4096, 'z');
  }
  const std::string before = ReadBytes(path());
  Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Open(path());
  EXPECT_EQ(store.status().code(), StatusCode::kDataLoss) << store.status().ToString();
  EXPECT_NE(store.status().message().find(path()), std::string::npos);
  EXPECT_EQ(ReadBytes(path()), before);
}

TEST_F(FileStoreTest, UnopenablePathIsInvalidArgument) {
  Result<std::unique_ptr<SqliteStore>> store =
      SqliteStore::Open("/nonexistent-dir-silhouette/store.db");
  EXPECT_EQ(store.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(SqliteStore::Open("").status().code(), StatusCode::kInvalidArgument);
}

// A trigger planted through another connection makes the second insert of a write fail
// halfway, after the first rows are in: the transaction must take them all back.
TEST_F(FileStoreTest, ForcedFailureMidSaveKeepsPreviousModel) {
  auto store = MustOpen(path());
  ASSERT_NE(store, nullptr);
  const ClassInfo chair = *store->CreateClass("chair", "");
  ASSERT_EQ(*store->SaveModel(ModelFor(chair)), 1);
  RawDb raw(path());
  raw.Exec(
      "CREATE TRIGGER fail_eigenspace BEFORE INSERT ON eigenspaces "
      "BEGIN SELECT RAISE(ABORT, 'forced failure'); END");
  Result<int64_t> failed = store->SaveModel(ModelFor(chair));
  ASSERT_FALSE(failed.ok());
  EXPECT_NE(failed.status().message().find("forced failure"), std::string::npos);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM models"), 1);
  EXPECT_EQ(store->GetClass("chair")->active_version, 1);
  Result<std::vector<ClassModel>> active = store->LoadActiveModels();
  ASSERT_TRUE(active.ok());
  ASSERT_EQ(active->size(), 1u);
  EXPECT_EQ((*active)[0].version, 1);

  raw.Exec("DROP TRIGGER fail_eigenspace");
  EXPECT_EQ(*store->SaveModel(ModelFor(chair)), 2);  // the failed save used no version
}

TEST_F(FileStoreTest, ForcedFailureMidAddExamplesAddsNothing) {
  auto store = MustOpen(path());
  ASSERT_NE(store, nullptr);
  const ClassInfo chair = *store->CreateClass("chair", "");
  NewExample e;
  e.source = "scan";
  e.contours = {Contour(0, true, 1), Contour(1, false, 2)};
  ASSERT_TRUE(store->AddExamples(chair.id, {e}).ok());
  RawDb raw(path());
  raw.Exec(
      "CREATE TRIGGER fail_feature BEFORE INSERT ON contour_features "
      "WHEN (SELECT count(*) FROM contour_features) >= 3 "
      "BEGIN SELECT RAISE(ABORT, 'forced failure'); END");
  EXPECT_FALSE(store->AddExamples(chair.id, {e, e}).ok());
  EXPECT_EQ(raw.Int("SELECT count(*) FROM examples"), 1);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM example_contours"), 2);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM contour_features"), 2);
  EXPECT_EQ(store->GetClass("chair")->num_examples, 1);
}

TEST_F(FileStoreTest, DeleteCascadesToExamplesAndModels) {
  auto store = MustOpen(path());
  ASSERT_NE(store, nullptr);
  for (const char* name : {"chair", "table"}) {
    const ClassInfo info = *store->CreateClass(name, "");
    NewExample e;
    e.source = "scan";
    e.contours = {Contour(0, true, 1), Contour(1, false, 2)};
    ASSERT_TRUE(store->AddExamples(info.id, {e}).ok());
    ASSERT_TRUE(store->SaveModel(ModelFor(info)).ok());
  }
  ASSERT_TRUE(store->DeleteClass("chair").ok());
  RawDb raw(path());
  EXPECT_EQ(raw.Int("SELECT count(*) FROM classes"), 1);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM examples"), 1);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM example_contours"), 2);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM contour_features"), 2);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM models"), 1);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM eigenspaces"), 1);
}

TEST_F(FileStoreTest, HeldWriteLockIsUnavailableAfterTimeout) {
  SqliteStore::Params params;
  params.busy_timeout_ms = 50;
  auto store = MustOpen(path(), params);
  ASSERT_NE(store, nullptr);
  RawDb raw(path());
  raw.Exec("BEGIN IMMEDIATE");
  Result<ClassInfo> blocked = store->CreateClass("chair", "");
  EXPECT_EQ(blocked.status().code(), StatusCode::kUnavailable) << blocked.status().ToString();
  raw.Exec("COMMIT");
  EXPECT_TRUE(store->CreateClass("chair", "").ok());
}

// Each case damages one column through a plain connection; loading must report it as
// DataLoss naming table, row and column, never crash.
TEST_F(FileStoreTest, CorruptRowsAreDataLoss) {
  struct Case {
    const char* sql;  // %ID% is replaced by the row's id
    const char* expected;
    bool contours;  // LoadContours (else LoadActiveModels)
  };
  const std::vector<Case> cases = {
      {"UPDATE models SET feature_mean = x'0102' WHERE id = %ID%", "column feature_mean", false},
      {"UPDATE models SET feature_scale = x'' WHERE id = %ID%", "column feature_scale", false},
      {"UPDATE models SET kernel = 7 WHERE id = %ID%", "column kernel", false},
      {"UPDATE models SET descriptor = 42 WHERE id = %ID%", "column descriptor", false},
      {"UPDATE models SET svm = 'not yaml {' WHERE id = %ID%", "column svm", false},
      {"UPDATE eigenspaces SET basis = substr(basis, 9) WHERE model_id = %ID%",
       "eigenspaces row %ID% column basis", false},
      {"UPDATE eigenspaces SET rows = 1000000000 WHERE model_id = %ID%",
       "eigenspaces row %ID% column basis", false},
      {"UPDATE eigenspaces SET singular_values = CAST(x'000000000000F87F' || "
       "substr(singular_values, 9) AS BLOB) WHERE model_id = %ID%",
       "eigenspaces row %ID% column singular_values", false},
      {"UPDATE example_contours SET points = x'010203' WHERE id = %ID%",
       "example_contours row %ID% column points", true},
      {"UPDATE contour_features SET dims = dims + 1 WHERE contour_id = %ID%", "column vector",
       true},
      {"UPDATE contour_features SET descriptor = 9 WHERE contour_id = %ID%", "column descriptor",
       true},
  };
  for (const Case& c : cases) {
    RemoveStoreFiles(path());
    auto store = MustOpen(path());
    ASSERT_NE(store, nullptr);
    const ClassInfo chair = *store->CreateClass("chair", "");
    NewExample e;
    e.source = "scan";
    e.contours = {Contour(0, true, 1)};
    ASSERT_TRUE(store->AddExamples(chair.id, {e}).ok());
    ASSERT_TRUE(store->SaveModel(ModelFor(chair)).ok());
    RawDb raw(path());
    const std::string id = std::to_string(
        raw.Int(c.contours ? "SELECT id FROM example_contours" : "SELECT id FROM models"));
    const auto with_id = [&](std::string s) {
      for (size_t at; (at = s.find("%ID%")) != std::string::npos;) s.replace(at, 4, id);
      return s;
    };
    raw.Exec(with_id(c.sql));
    const Status status =
        c.contours ? store->LoadContours(chair.id).status() : store->LoadActiveModels().status();
    EXPECT_EQ(status.code(), StatusCode::kDataLoss) << c.sql << ": " << status.ToString();
    EXPECT_NE(status.message().find(with_id(c.expected)), std::string::npos)
        << c.sql << ": " << status.message();
  }
}

}  // namespace
}  // namespace silhouette

namespace silhouette {
namespace {

// Online backup and restore: the backup is a store of its own; a restore
// replaces everything, and a bad file changes nothing.
TEST_F(FileStoreTest, BackupWhileOpenAndRestoreReplaceTheWholeStore) {
  auto store = MustOpen(path());
  ASSERT_NE(store, nullptr);
  const int64_t cup = store->CreateClass("cup", "kept")->id;
  ASSERT_TRUE(store->AddStereoExamples(cup, {MakeStereoExample(0.12, 1)}).ok());
  const std::string backup = path() + ".backup";
  RemoveStoreFiles(backup);
  ASSERT_TRUE(store->BackupTo(backup).ok());
  EXPECT_EQ(store->BackupTo(backup).code(), StatusCode::kInvalidArgument);  // never overwritten
  {
    auto copy = MustOpen(backup);
    ASSERT_NE(copy, nullptr);
    Result<ClassInfo> c = copy->GetClass("cup");
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    EXPECT_EQ(c->num_stereo_examples, 1);
    EXPECT_TRUE(copy->CheckIntegrity().ok());
  }

  ASSERT_TRUE(store->CreateClass("chair", "after the backup").ok());
  ASSERT_TRUE(store->DeleteClass("cup").ok());
  ASSERT_TRUE(store->RestoreFrom(backup).ok());
  Result<std::vector<ClassInfo>> classes = store->ListClasses();
  ASSERT_TRUE(classes.ok());
  ASSERT_EQ(classes->size(), 1u);
  EXPECT_EQ((*classes)[0].name, "cup");
  EXPECT_EQ((*classes)[0].num_stereo_examples, 1);
  EXPECT_TRUE(store->CheckIntegrity().ok());
  // The store keeps working after the restore, and a reopen sees the same.
  ASSERT_TRUE(store->CreateClass("lamp", "").ok());
  store.reset();
  auto reopened = MustOpen(path());
  ASSERT_NE(reopened, nullptr);
  EXPECT_EQ(reopened->ListClasses()->size(), 2u);
  RemoveStoreFiles(backup);
}

TEST_F(FileStoreTest, RestoreRefusesAFileThatIsNotAStoreAndChangesNothing) {
  auto store = MustOpen(path());
  ASSERT_NE(store, nullptr);
  ASSERT_TRUE(store->CreateClass("cup", "").ok());
  const std::string garbage = path() + ".garbage";
  std::ofstream(garbage) << "not a database at all, just text\n";
  Status s = store->RestoreFrom(garbage);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s.ToString();
  std::filesystem::remove(garbage);
  const std::string foreign = path() + ".foreign";
  RemoveStoreFiles(foreign);
  {
    RawDb raw(foreign);
    raw.Exec("CREATE TABLE other (x INTEGER)");
  }
  s = store->RestoreFrom(foreign);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s.ToString();
  EXPECT_NE(s.message().find("silhouette store"), std::string::npos) << s.message();
  EXPECT_EQ(store->RestoreFrom(path() + ".missing").code(), StatusCode::kInvalidArgument);
  Result<std::vector<ClassInfo>> classes = store->ListClasses();
  ASSERT_TRUE(classes.ok());
  ASSERT_EQ(classes->size(), 1u);
  EXPECT_EQ((*classes)[0].name, "cup");
  EXPECT_TRUE(store->CheckIntegrity().ok());
  RemoveStoreFiles(foreign);
}

// ---- scale-out: change generation and training leases -----------------------

TEST_F(FileStoreTest, MigratesASchemaThreeStoreToLeasesAndAGeneration) {
  int64_t cup_id = 0;
  {
    auto store = MustOpen(path());
    ASSERT_NE(store, nullptr);
    cup_id = store->CreateClass("cup", "")->id;
    ASSERT_TRUE(store->SaveModel(ModelFor(*store->GetClass("cup"))).ok());
  }
  {
    RawDb raw(path());
    DropSchemaFourTables(&raw);
    raw.Exec("PRAGMA user_version = 3");
  }
  auto store = MustOpen(path());
  ASSERT_NE(store, nullptr);
  EXPECT_EQ(store->LoadActiveModels()->size(), 1u);
  const int64_t generation = *store->ChangeGeneration();
  EXPECT_TRUE(store->AcquireTrainingLease(cup_id, "me", 1000).ok());
  ASSERT_TRUE(store->CreateClass("lamp", "").ok());
  EXPECT_GT(*store->ChangeGeneration(), generation);
  RawDb raw(path());
  EXPECT_EQ(raw.Int("PRAGMA user_version"), SqliteStore::kSchemaVersion);
}

TEST_F(FileStoreTest, MigratesASchemaFourStoreKeepingItsModelsUncalibrated) {
  {
    auto store = MustOpen(path());
    ASSERT_NE(store, nullptr);
    ASSERT_TRUE(store->CreateClass("cup", "").ok());
    ASSERT_TRUE(store->SaveModel(ModelFor(*store->GetClass("cup"))).ok());
  }
  {
    RawDb raw(path());
    DropSchemaFiveColumns(&raw);
    raw.Exec("PRAGMA user_version = 4");
  }
  auto store = MustOpen(path());
  ASSERT_NE(store, nullptr);
  Result<std::vector<ClassModel>> models = store->LoadActiveModels();
  ASSERT_TRUE(models.ok()) << models.status().ToString();
  ASSERT_EQ(models->size(), 1u);
  EXPECT_DOUBLE_EQ((*models)[0].calibration.threshold, 0.0);  // the paper's margin 0
  EXPECT_DOUBLE_EQ((*models)[0].calibration.target_fp_rate, 0.0);
  ClassModel calibrated = ModelFor(*store->GetClass("cup"));
  calibrated.calibration.threshold = -0.5;
  calibrated.calibration.target_fp_rate = 0.002;
  ASSERT_TRUE(store->SaveModel(calibrated).ok());
  EXPECT_DOUBLE_EQ((*store->LoadActiveModels())[0].calibration.threshold, -0.5);
  RawDb raw(path());
  EXPECT_EQ(raw.Int("PRAGMA user_version"), SqliteStore::kSchemaVersion);
}

// A store written before the region scale (schema 5) migrates: its stereo rows keep
// their scales, with region scale 0 (not measured), and new rows keep theirs.
TEST_F(FileStoreTest, MigratesASchemaFiveStoreKeepingItsStereoRows) {
  int64_t cup_id = 0;
  {
    auto store = MustOpen(path());
    ASSERT_NE(store, nullptr);
    cup_id = store->CreateClass("cup", "")->id;
    ASSERT_TRUE(store->AddStereoExamples(cup_id, {MakeStereoExample(0.12, 1)}).ok());
  }
  {
    RawDb raw(path());
    DropSchemaSixColumns(&raw);
    raw.Exec("PRAGMA user_version = 5");
  }
  auto store = MustOpen(path());
  ASSERT_NE(store, nullptr);
  StereoExample measured = MakeStereoExample(0.12, 2);
  measured.region_silhouette_scale_m = 0.1;
  ASSERT_TRUE(store->AddStereoExamples(cup_id, {measured}).ok());
  Result<std::vector<StereoSignature>> sigs = store->LoadStereoSignatures();
  ASSERT_TRUE(sigs.ok()) << sigs.status().ToString();
  ASSERT_EQ(sigs->size(), 1u);
  ASSERT_EQ((*sigs)[0].examples.size(), 2u);
  EXPECT_EQ((*sigs)[0].examples[0].scale_m, 0.12);
  EXPECT_EQ((*sigs)[0].examples[0].silhouette_scale_m, 1.25 * 0.12);
  EXPECT_EQ((*sigs)[0].examples[0].region_silhouette_scale_m, 0);
  EXPECT_EQ((*sigs)[0].examples[1].region_silhouette_scale_m, 0.1);
  EXPECT_TRUE(store->CheckIntegrity().ok());
  RawDb raw(path());
  EXPECT_EQ(raw.Int("PRAGMA user_version"), SqliteStore::kSchemaVersion);
}

TEST_F(FileStoreTest, ChangeGenerationMovesOnEveryContentWriteSeenByOtherConnections) {
  auto a = MustOpen(path());
  auto b = MustOpen(path());
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  int64_t last = *b->ChangeGeneration();
  // Each write through `a` must show in `b`'s generation (another process or replica).
  const auto expect_moved = [&](const char* what) {
    Result<int64_t> now = b->ChangeGeneration();
    ASSERT_TRUE(now.ok()) << now.status().ToString();
    EXPECT_GT(*now, last) << what;
    last = *now;
  };
  const ClassInfo cup = *a->CreateClass("cup", "");
  expect_moved("CreateClass");
  NewExample example;
  example.source = "scan";
  example.contours = {Contour(0, true, 2), Contour(0, false, 3)};
  ASSERT_TRUE(a->AddExamples(cup.id, {example}).ok());
  expect_moved("AddExamples");
  const int64_t contour_id = a->LoadContours(cup.id)->front().id;
  ContourFeature feature{contour_id, DescriptorKind::kZernike, FeatureVector::Ones(4)};
  ASSERT_TRUE(a->AddFeatures({feature}).ok());
  expect_moved("AddFeatures");
  ASSERT_TRUE(a->SaveModel(ModelFor(cup)).ok());
  expect_moved("SaveModel");
  ASSERT_TRUE(a->AddStereoExamples(cup.id, {MakeStereoExample(0.1, 1)}).ok());
  expect_moved("AddStereoExamples");

  // Neither leases, nor reads, nor refused writes change it.
  ASSERT_TRUE(a->AcquireTrainingLease(cup.id, "replica-a", 60000).ok());
  ASSERT_TRUE(a->ReleaseTrainingLease(cup.id, "replica-a").ok());
  ASSERT_TRUE(a->ListClasses().ok());
  EXPECT_FALSE(a->CreateClass("cup", "again").ok());
  EXPECT_EQ(*b->ChangeGeneration(), last);

  ASSERT_TRUE(a->DeleteClass("cup").ok());
  expect_moved("DeleteClass");
}

TEST_F(FileStoreTest, RestoreMovesTheChangeGenerationPastBothStores) {
  auto store = MustOpen(path());
  ASSERT_NE(store, nullptr);
  ASSERT_TRUE(store->CreateClass("cup", "").ok());
  const std::string backup = path() + ".backup";
  RemoveStoreFiles(backup);
  ASSERT_TRUE(store->BackupTo(backup).ok());
  for (const char* name : {"a", "b", "c"}) ASSERT_TRUE(store->CreateClass(name, "").ok());
  const int64_t before = *store->ChangeGeneration();
  ASSERT_TRUE(store->RestoreFrom(backup).ok());
  // The backup's own counter is behind; a poller must still see a change.
  EXPECT_GT(*store->ChangeGeneration(), before);
  RemoveStoreFiles(backup);
}

TEST_F(FileStoreTest, TrainingLeaseIsExclusiveRenewableAndExpires) {
  auto a = MustOpen(path());
  auto b = MustOpen(path());
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  const int64_t cup = a->CreateClass("cup", "")->id;
  const int64_t lamp = a->CreateClass("lamp", "")->id;

  ASSERT_TRUE(a->AcquireTrainingLease(cup, "replica-a", 60000).ok());
  Status held = b->AcquireTrainingLease(cup, "replica-b", 60000);
  EXPECT_EQ(held.code(), StatusCode::kFailedPrecondition) << held.ToString();
  EXPECT_NE(held.message().find("replica-a"), std::string::npos) << held.message();
  // Another class is free; the holder renews its own lease.
  EXPECT_TRUE(b->AcquireTrainingLease(lamp, "replica-b", 60000).ok());
  EXPECT_TRUE(a->AcquireTrainingLease(cup, "replica-a", 60000).ok());
  // Someone else's release leaves the lease in place; the holder's frees it.
  ASSERT_TRUE(b->ReleaseTrainingLease(cup, "replica-b").ok());
  EXPECT_EQ(b->AcquireTrainingLease(cup, "replica-b", 60000).code(),
            StatusCode::kFailedPrecondition);
  ASSERT_TRUE(a->ReleaseTrainingLease(cup, "replica-a").ok());
  EXPECT_TRUE(b->AcquireTrainingLease(cup, "replica-b", 60000).ok());
  EXPECT_EQ(a->AcquireTrainingLease(cup, "replica-a", 60000).code(),
            StatusCode::kFailedPrecondition);

  // The lease of a replica that died (never released) expires: its expiry moved into
  // the past (the epoch's first millisecond), rather than waited for.
  {
    RawDb raw(path());
    raw.Exec("UPDATE training_leases SET expires_unix_ms = 1 WHERE class_id = " +
             std::to_string(cup));
  }
  EXPECT_TRUE(a->AcquireTrainingLease(cup, "replica-a", 60000).ok());

  // Deleting the class drops its lease; unknown classes and bad arguments are refused.
  ASSERT_TRUE(a->DeleteClass("cup").ok());
  RawDb raw(path());
  EXPECT_EQ(raw.Int("SELECT count(*) FROM training_leases WHERE class_id = " + std::to_string(cup)),
            0);
  EXPECT_EQ(a->AcquireTrainingLease(cup, "replica-a", 60000).code(), StatusCode::kNotFound);
  EXPECT_EQ(a->AcquireTrainingLease(lamp, "", 60000).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(a->AcquireTrainingLease(lamp, "replica-a", 0).code(), StatusCode::kInvalidArgument);
}

// ---- export / import of one class -------------------------------------------

TEST_P(StoreTest, ExportedClassImportsWholeIntoAnotherStore) {
  const ClassInfo cup = MustCreate("cup");
  NewExample first{.source = "scan", .contours = {Contour(0, true, 2), Contour(1, false, 3)}};
  NewExample second{.source = "silhouette", .contours = {Contour(0, true, 4)}};
  ASSERT_TRUE(store_->AddExamples(cup.id, {first, second}).ok());
  ASSERT_TRUE(store_->AddStereoExamples(cup.id, {MakeStereoExample(0.12, 2)}).ok());
  ASSERT_TRUE(store_->SaveModel(ModelFor(cup)).ok());
  ASSERT_TRUE(store_->SaveModel(ModelFor(cup)).ok());
  MustCreate("lamp");  // another class stays behind

  Result<ClassBundle> bundle = store_->ExportClass("cup");
  ASSERT_TRUE(bundle.ok()) << bundle.status().ToString();
  EXPECT_EQ(bundle->description, "a cup");
  ASSERT_EQ(bundle->examples.size(), 2u);
  EXPECT_EQ(bundle->examples[1].source, "silhouette");
  ASSERT_EQ(bundle->examples[0].contours.size(), 2u);
  ExpectSameContour(bundle->examples[0].contours[1], first.contours[1]);
  ASSERT_EQ(bundle->stereo_examples.size(), 1u);
  ASSERT_TRUE(bundle->model.has_value());
  EXPECT_EQ(bundle->exported_version, 2);

  auto other = MustOpen(":memory:");
  ASSERT_NE(other, nullptr);
  MustCreate("unrelated");
  ASSERT_TRUE(other->CreateClass("first", "").ok());  // ids differ between the stores
  bundle->name = "mug";
  Result<ClassInfo> imported = other->ImportClass(*bundle);
  ASSERT_TRUE(imported.ok()) << imported.status().ToString();
  EXPECT_EQ(imported->name, "mug");
  EXPECT_EQ(imported->num_examples, 2);
  EXPECT_EQ(imported->num_positive_contours, 2);
  EXPECT_EQ(imported->num_negative_contours, 1);
  EXPECT_EQ(imported->num_stereo_examples, 1);
  EXPECT_EQ(imported->active_version, 1);
  Result<std::vector<ClassModel>> models = other->LoadActiveModels();
  ASSERT_TRUE(models.ok());
  ASSERT_EQ(models->size(), 1u);
  EXPECT_EQ((*models)[0].class_name, "mug");
  for (const FeatureVector& probe : TrainedModel().probes) {
    EXPECT_DOUBLE_EQ((*models)[0].descriptors[0].Score(probe), TrainedModel().model.Score(probe));
  }
  // Imported twice under one name: AlreadyExists, nothing added.
  EXPECT_EQ(other->ImportClass(*bundle).status().code(), StatusCode::kAlreadyExists);
  EXPECT_EQ(other->ListClasses()->size(), 2u);
  EXPECT_EQ(store_->ExportClass("nobody").status().code(), StatusCode::kNotFound);
}

TEST_P(StoreTest, ImportWithABadPartStoresNothing) {
  const ClassInfo cup = MustCreate("cup");
  ASSERT_TRUE(
      store_->AddExamples(cup.id, {NewExample{.source = "scan", .contours = {Contour(0, true, 2)}}})
          .ok());
  ASSERT_TRUE(store_->SaveModel(ModelFor(cup)).ok());
  Result<ClassBundle> bundle = store_->ExportClass("cup");
  ASSERT_TRUE(bundle.ok());
  const int64_t generation = *store_->ChangeGeneration();

  ClassBundle bad_stereo = *bundle;
  bad_stereo.name = "mug";
  bad_stereo.stereo_examples = {MakeStereoExample(-1, 1)};
  Status s = store_->ImportClass(bad_stereo).status();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s.ToString();
  EXPECT_NE(s.message().find("stereo_examples[0]"), std::string::npos) << s.message();

  ClassBundle bad_model = *bundle;
  bad_model.name = "mug";
  bad_model.model->descriptors.clear();
  EXPECT_EQ(store_->ImportClass(bad_model).status().code(), StatusCode::kInvalidArgument);

  ClassBundle bad_name = *bundle;
  bad_name.name = "";
  EXPECT_EQ(store_->ImportClass(bad_name).status().code(), StatusCode::kInvalidArgument);

  EXPECT_EQ(store_->GetClass("mug").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->ListClasses()->size(), 1u);
  EXPECT_EQ(*store_->ChangeGeneration(), generation);
}

}  // namespace
}  // namespace silhouette
