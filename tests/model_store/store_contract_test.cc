// The ModelStore contract (model_store.h), one suite over every back end: SQLite in
// memory, a SQLite file, and a throw-away PostgreSQL database. Round trips bit for bit,
// error codes and the fields they name, all-or-nothing writes, cascades, concurrent
// connections, export and import across back ends. Where the store can be reached by a
// second connection (a file, PostgreSQL) reads go through it, and row counts are read
// with a plain connection, to show a refused call stored nothing. What only one back end
// does (files, migrations, backups, damaged rows, replicas): sqlite_store_test.cc,
// postgres_store_test.cc, postgres_replicas_test.cc.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <ostream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "model_store/model_store.h"
#include "tests/model_store/postgres_test_support.h"
#include "tests/model_store/store_test_data.h"

namespace silhouette {
namespace {

namespace fs = std::filesystem;
using testing::ExpectCalibrationRoundTrip;
using testing::ExpectSameContour;
using testing::ExpectSameModel;
using testing::ExpectVersionLifecycle;
using testing::MakeContour;
using testing::MakeStereoExample;
using testing::ModelFor;
using testing::RawPg;
using testing::SharedPostgres;
using testing::SharedPostgresStatus;
using testing::TrainedModel;

enum class Backend { kSqliteMemory, kSqliteFile, kPostgres };

std::string BackendName(Backend b) {
  switch (b) {
    case Backend::kSqliteMemory:
      return "SqliteMemory";
    case Backend::kSqliteFile:
      return "SqliteFile";
    case Backend::kPostgres:
      return "Postgres";
  }
  return "?";
}
void PrintTo(Backend b, std::ostream* os) { *os << BackendName(b); }

// The content tables, in the order RowCounts lists them.
constexpr const char* kContentTables[] = {"classes",          "examples",       "example_contours",
                                          "contour_features", "models",         "eigenspaces",
                                          "stereo_examples",  "training_leases"};

// The one integer `sql` (test-only text) gives on the SQLite file at `path`, read with a
// plain connection of its own.
int64_t SqliteInt(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  int64_t value = -1;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr) == SQLITE_OK &&
        sqlite3_step(stmt) == SQLITE_ROW) {
      value = sqlite3_column_int64(stmt, 0);
    }
    sqlite3_finalize(stmt);
  }
  sqlite3_close(db);
  EXPECT_GE(value, 0) << sql << " on " << path;
  return value;
}

class StoreContractTest : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override {
    location_ = NewLocation();
    ASSERT_FALSE(location_.empty());
    store_ = MustOpen(location_);
    ASSERT_NE(store_, nullptr);
  }

  void TearDown() override {
    store_.reset();
    for (const std::string& path : files_) {
      for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(path + suffix);
    }
  }

  // A new, empty store of the test's kind ("" after a failure).
  std::string NewLocation() {
    switch (GetParam()) {
      case Backend::kSqliteMemory:
        return ":memory:";
      case Backend::kSqliteFile: {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        std::string name = info->name();
        for (char& c : name) {
          if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
        }
        const std::string path =
            (fs::temp_directory_path() / ("silhouette_contract_" + std::to_string(getpid()) + "_" +
                                          name + "_" + std::to_string(files_.size()) + ".db"))
                .string();
        for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(path + suffix);
        files_.push_back(path);
        return path;
      }
      case Backend::kPostgres:
        return NewPostgresLocation();
    }
    return "";
  }

  // A new database on the test process's PostgreSQL server. Not a skip when the server
  // cannot start: the test command installs PostgreSQL, so its absence is a failure.
  static std::string NewPostgresLocation() {
    static std::atomic<int> next{0};
    if (SharedPostgres() == nullptr) {
      ADD_FAILURE() << SharedPostgresStatus().ToString();
      return "";
    }
    Result<std::string> db = SharedPostgres()->CreateDatabase("contract_" + std::to_string(next++));
    EXPECT_TRUE(db.ok()) << db.status().ToString();
    return db.ok() ? *db : "";
  }

  static std::unique_ptr<ModelStore> MustOpen(const std::string& location) {
    Result<std::unique_ptr<ModelStore>> store = OpenModelStore(location);
    EXPECT_TRUE(store.ok()) << location << ": " << store.status().ToString();
    return store.ok() ? std::move(store).value() : nullptr;
  }

  // Another connection to the test's store, as another process or replica would open it;
  // nullptr for SQLite's :memory:, which is private to its connection.
  std::unique_ptr<ModelStore> SecondConnection() {
    if (GetParam() == Backend::kSqliteMemory) return nullptr;
    return MustOpen(location_);
  }

  // Whether a plain connection can look at what the store wrote (not in :memory:).
  bool inspectable() const { return GetParam() != Backend::kSqliteMemory; }

  int64_t RowCount(const std::string& table) {
    const std::string sql = "SELECT count(*) FROM " + table;
    if (GetParam() == Backend::kPostgres) return RawPg(location_).Int(sql);
    return SqliteInt(location_, sql);
  }

  // "classes=N examples=N ... " for every content table; "" where not inspectable.
  std::string RowCounts() {
    if (!inspectable()) return "";
    std::string counts;
    for (const char* table : kContentTables) {
      counts += std::string(table) + "=" + std::to_string(RowCount(table)) + " ";
    }
    return counts;
  }

  ClassInfo MustCreate(const std::string& name) {
    Result<ClassInfo> info = store_->CreateClass(name, "a " + name);
    EXPECT_TRUE(info.ok()) << info.status().ToString();
    return info.ok() ? *info : ClassInfo{};
  }

  std::string location_;
  std::unique_ptr<ModelStore> store_;
  std::vector<std::string> files_;  // SQLite files this test made, removed at the end
};

TEST_P(StoreContractTest, CreateListGetDelete) {
  const ClassInfo table = MustCreate("table");
  const ClassInfo chair = MustCreate("chair");
  MustCreate("Zebra");
  EXPECT_NE(table.id, chair.id);
  EXPECT_EQ(chair.description, "a chair");
  EXPECT_GT(chair.created_unix_ms, 1600000000000);  // the database's clock, in ms
  EXPECT_EQ(chair.active_version, 0);
  EXPECT_EQ(chair.num_examples, 0);

  Result<std::vector<ClassInfo>> all = store_->ListClasses();
  ASSERT_TRUE(all.ok()) << all.status().ToString();
  ASSERT_EQ(all->size(), 3u);
  // Byte order, as SQLite compares, whatever the database's collation.
  EXPECT_EQ((*all)[0].name, "Zebra");
  EXPECT_EQ((*all)[1].name, "chair");
  EXPECT_EQ((*all)[2].name, "table");

  Result<ClassInfo> got = store_->GetClass("table");
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->id, table.id);
  EXPECT_EQ(got->created_unix_ms, table.created_unix_ms);

  ASSERT_TRUE(store_->DeleteClass("chair").ok());
  EXPECT_EQ(store_->GetClass("chair").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->ListClasses()->size(), 2u);
}

TEST_P(StoreContractTest, DuplicateNameIsAlreadyExistsAndKeepsTheFirst) {
  MustCreate("chair");
  Result<ClassInfo> again = store_->CreateClass("chair", "other");
  EXPECT_EQ(again.status().code(), StatusCode::kAlreadyExists);
  EXPECT_EQ(again.status().message(), "class.name: 'chair' already exists");
  EXPECT_EQ(store_->GetClass("chair")->description, "a chair");
  // The refused insert left no transaction open: the store goes on working.
  EXPECT_TRUE(store_->CreateClass("table", "").ok());
}

TEST_P(StoreContractTest, UnknownIsNotFound) {
  const ClassInfo chair = MustCreate("chair");
  const int64_t unknown = chair.id + 1000;
  EXPECT_EQ(store_->GetClass("sofa").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->DeleteClass("sofa").code(), StatusCode::kNotFound);
  Result<std::vector<int64_t>> added = store_->AddExamples(unknown, {});
  EXPECT_EQ(added.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(added.status().message(), "class id " + std::to_string(unknown) + ": not found");
  EXPECT_EQ(store_->LoadContours(unknown).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->AddStereoExamples(unknown, {MakeStereoExample(0.1, 1)}).status().code(),
            StatusCode::kNotFound);
  EXPECT_EQ(
      store_->AddFeatures({{unknown, DescriptorKind::kZernike, FeatureVector::Ones(3)}}).code(),
      StatusCode::kNotFound);
  ClassModel model = ModelFor(chair);
  model.class_id = unknown;
  model.class_name = "";
  EXPECT_EQ(store_->SaveModel(model).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->ExportClass("sofa").status().code(), StatusCode::kNotFound);
}

// Every kind of bad input is refused before the store writes, with the field named, and
// leaves every table as it was.
TEST_P(StoreContractTest, BadInputIsRefusedNamingTheFieldAndStoresNothing) {
  const ClassInfo chair = MustCreate("chair");
  NewExample good;
  good.source = "scan";
  good.contours = {MakeContour(0, true, 1)};
  ASSERT_TRUE(store_->AddExamples(chair.id, {good}).ok());
  const int64_t contour = store_->LoadContours(chair.id)->front().id;
  const std::string before = RowCounts();
  const int64_t generation = *store_->ChangeGeneration();

  const auto refused = [](const Status& s, const std::string& field) {
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << field << ": " << s.ToString();
    EXPECT_NE(s.message().find(field), std::string::npos) << field << ": " << s.message();
  };
  for (const std::string& name :
       {std::string(), std::string(129, 'x'), std::string("a\nb"), std::string("\xff\xfe")}) {
    refused(store_->CreateClass(name, "").status(), "class.name: ");
  }
  refused(store_->CreateClass("ok", std::string("a\0b", 3)).status(), "class.description");

  NewExample nan = good;
  nan.contours[0].features[DescriptorKind::kEigenCss](2) = std::nan("");
  refused(store_->AddExamples(chair.id, {good, nan}).status(),
          "examples[1].contours[0].features[1]: not finite");
  NewExample no_points = good;
  no_points.contours[0].points.clear();
  refused(store_->AddExamples(chair.id, {no_points}).status(), "examples[0].contours[0].points");
  NewExample bad_source = good;
  bad_source.source = "";
  refused(store_->AddExamples(chair.id, {bad_source}).status(), "examples[0].source");

  refused(store_->AddFeatures({{contour, DescriptorKind::kZernike, FeatureVector::Ones(4)},
                               {contour, static_cast<DescriptorKind>(99), FeatureVector::Ones(4)}}),
          "features[1]");
  refused(store_->AddFeatures({{contour, DescriptorKind::kZernike, FeatureVector()}}),
          "features[0]");

  ClassModel twice = ModelFor(chair);
  twice.descriptors.push_back(TrainedModel().model);
  refused(store_->SaveModel(twice).status(), "model.descriptors[1].kind: repeated");
  ClassModel empty = ModelFor(chair);
  empty.descriptors.clear();
  refused(store_->SaveModel(empty).status(), "model.descriptors: empty");
  ClassModel misnamed = ModelFor(chair);
  misnamed.class_name = "table";  // checked against the stored class, inside the write
  refused(store_->SaveModel(misnamed).status(), "model.class_name");

  StereoExample three = MakeStereoExample(0.1, 2);
  three.colour.regions.push_back(three.colour.regions[0]);
  StereoExample bright = MakeStereoExample(0.1, 1);
  bright.colour.regions[0].mean(1) = 300;
  StereoExample no_scale = MakeStereoExample(0, 1);
  StereoExample short_boundary = MakeStereoExample(0.1, 1);
  short_boundary.boundary.resize(2);
  StereoExample negative_region = MakeStereoExample(0.1, 1);
  negative_region.region_silhouette_scale_m = -0.1;
  for (const auto& [bad, field] : std::vector<std::pair<StereoExample, std::string>>{
           {negative_region, "stereo_examples[1].region_silhouette_scale_m"},
           {three, "stereo_examples[1].colour.regions"},
           {bright, "stereo_examples[1].colour.regions[0].mean"},
           {MakeStereoExample(std::nan(""), 1), "stereo_examples[1].scale_m"},
           {no_scale, "neither scale_m nor silhouette_scale_m"},
           {short_boundary, "stereo_examples[1].boundary"}}) {
    refused(store_->AddStereoExamples(chair.id, {MakeStereoExample(0.2, 1), bad}).status(), field);
  }
  refused(store_->AcquireTrainingLease(chair.id, "", 1000), "lease.owner");
  refused(store_->AcquireTrainingLease(chair.id, "a", 0), "lease.ttl_ms");

  EXPECT_EQ(RowCounts(), before);
  EXPECT_EQ(*store_->ChangeGeneration(), generation);
  EXPECT_EQ(store_->GetClass("chair")->active_version, 0);
  EXPECT_EQ(store_->ListClasses()->size(), 1u);
  // The longest name is accepted.
  EXPECT_TRUE(store_->CreateClass(std::string(128, 'x'), "").ok());
}

TEST_P(StoreContractTest, AddExamplesRoundTrip) {
  const ClassInfo chair = MustCreate("chair");
  const ClassInfo other = MustCreate("other");
  std::vector<NewExample> examples(2);
  examples[0].source = "scan";
  examples[0].contours = {MakeContour(0, true, 1), MakeContour(0, false, 2),
                          MakeContour(1, false, 3)};
  examples[1].source = "silhouette";
  examples[1].contours = {MakeContour(2, true, 4)};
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

TEST_P(StoreContractTest, AddFeaturesKeepsNewDescriptorsOfStoredContours) {
  const ClassInfo chair = MustCreate("chair");
  std::vector<NewExample> examples(1);
  examples[0].source = "scan";
  examples[0].contours = {MakeContour(0, true, 1), MakeContour(0, false, 2)};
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
  const Status missing =
      store_->AddFeatures({{first, DescriptorKind::kZernike, FeatureVector::Ones(42)},
                           {second + 1000, DescriptorKind::kZernike, FeatureVector::Ones(42)}});
  EXPECT_EQ(missing.code(), StatusCode::kNotFound);
  EXPECT_EQ(missing.message(),
            "features[1].contour_id: no contour " + std::to_string(second + 1000));
  EXPECT_EQ(store_->AddFeatures({{first, static_cast<DescriptorKind>(99), hu}}).code(),
            StatusCode::kInvalidArgument);
  back = store_->LoadContours(chair.id);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ((*back)[0].features.count(DescriptorKind::kZernike), 0u);
  EXPECT_TRUE(store_->AddFeatures({}).ok());
}

TEST_P(StoreContractTest, InvalidExamplesAddNothing) {
  const ClassInfo chair = MustCreate("chair");
  std::vector<NewExample> examples(2);
  examples[0].source = "scan";
  examples[0].contours = {MakeContour(0, true, 1)};
  examples[1].source = "scan";
  examples[1].contours = {MakeContour(0, true, 2)};
  examples[1].contours[0].features[DescriptorKind::kEigenCss](0) = std::nan("");
  Result<std::vector<int64_t>> ids = store_->AddExamples(chair.id, examples);
  EXPECT_EQ(ids.status().code(), StatusCode::kInvalidArgument);
  Result<ClassInfo> info = store_->GetClass("chair");
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->num_examples, 0);
}

TEST_P(StoreContractTest, SavedModelsRoundTripBitForBitThroughAnotherConnection) {
  const ClassInfo chair = MustCreate("chair");
  const ClassInfo table = MustCreate("table");
  EXPECT_EQ(*store_->SaveModel(ModelFor(chair)), 1);
  EXPECT_EQ(*store_->SaveModel(ModelFor(chair)), 2);

  const std::unique_ptr<ModelStore> second = SecondConnection();
  ModelStore* other = second != nullptr ? second.get() : store_.get();
  Result<std::vector<ClassModel>> active = other->LoadActiveModels();
  ASSERT_TRUE(active.ok()) << active.status().ToString();
  ASSERT_EQ(active->size(), 1u);  // the table was never trained
  EXPECT_EQ((*active)[0].class_id, chair.id);
  EXPECT_EQ((*active)[0].class_name, "chair");
  EXPECT_EQ((*active)[0].version, 2);
  ASSERT_EQ((*active)[0].descriptors.size(), 1u);
  ExpectSameModel(TrainedModel().model, (*active)[0].descriptors[0]);

  Result<ClassInfo> info = other->GetClass("chair");
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->active_version, 2);
  EXPECT_DOUBLE_EQ(info->active_cv_auc, TrainedModel().model.svm.selection().cv_auc);
  EXPECT_EQ(other->GetClass("table")->active_version, 0);
  if (inspectable()) {
    EXPECT_EQ(RowCount("models"), 2);
    EXPECT_EQ(RowCount("eigenspaces"), 2);
  }
  (void)table;
}

TEST_P(StoreContractTest, ModelCalibrationRoundTripsThroughAnotherConnection) {
  const ClassInfo chair = MustCreate("chair");
  const std::unique_ptr<ModelStore> second = SecondConnection();
  ModelStore* other = second != nullptr ? second.get() : store_.get();
  ExpectCalibrationRoundTrip(*store_, *other, chair);
}

TEST_P(StoreContractTest, VersionsAreListedActivatedAndPrunedThroughAnotherConnection) {
  const ClassInfo chair = MustCreate("chair");
  const std::unique_ptr<ModelStore> second = SecondConnection();
  ModelStore* other = second != nullptr ? second.get() : store_.get();
  ExpectVersionLifecycle(*store_, *other, chair);
}

TEST_P(StoreContractTest, FailedSaveForDeletedClassChangesNothing) {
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

TEST_P(StoreContractTest, DeleteCascadesToEverythingOfTheClass) {
  for (const char* name : {"chair", "table"}) {
    const ClassInfo info = MustCreate(name);
    NewExample e;
    e.source = "scan";
    e.contours = {MakeContour(0, true, 1), MakeContour(1, false, 2)};
    ASSERT_TRUE(store_->AddExamples(info.id, {e}).ok());
    ASSERT_TRUE(store_->SaveModel(ModelFor(info)).ok());
    ASSERT_TRUE(store_->AddStereoExamples(info.id, {MakeStereoExample(0.2, 1)}).ok());
    ASSERT_TRUE(store_->AcquireTrainingLease(info.id, "replica-a", 60000).ok());
  }
  ASSERT_TRUE(store_->DeleteClass("chair").ok());
  EXPECT_EQ(store_->ListClasses()->size(), 1u);
  EXPECT_EQ(store_->LoadActiveModels()->size(), 1u);
  EXPECT_EQ(store_->LoadStereoSignatures()->size(), 1u);
  if (inspectable()) {
    EXPECT_EQ(RowCounts(),
              "classes=1 examples=1 example_contours=2 contour_features=2 models=1 eigenspaces=1 "
              "stereo_examples=1 training_leases=1 ");
  }
}

TEST_P(StoreContractTest, ConcurrentReadersAndWriters) {
  constexpr int kWriters = 2;
  constexpr int kClassesPerWriter = 8;
  // Where the store can be shared, the second writer uses a connection of its own (as
  // another process would); the database's write lock orders the two writers.
  const std::unique_ptr<ModelStore> second = SecondConnection();
  std::atomic<int> writers_left{kWriters};
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (int w = 0; w < kWriters; ++w) {
    threads.emplace_back([&, w] {
      ModelStore* store = (w == 1 && second) ? second.get() : store_.get();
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
        e.contours = {MakeContour(0, true, i + 1), MakeContour(0, false, i + 2)};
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
}

TEST_P(StoreContractTest, StereoExamplesRoundTripBesideRangeExamples) {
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
  range[0].contours = {MakeContour(0, true, 1)};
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

TEST_P(StoreContractTest, BadStereoExamplesAreRefusedAndNothingIsStored) {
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

// A smooth object's pair gives no D (too few curve features) but a silhouette scale: it
// is stored, and comes back with D 0.
TEST_P(StoreContractTest, StereoExampleWithOnlyASilhouetteScaleIsStored) {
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

TEST_P(StoreContractTest, ExportedClassImportsWholeIntoAStoreOfAnotherKind) {
  const ClassInfo cup = MustCreate("cup");
  NewExample first{.source = "scan",
                   .contours = {MakeContour(0, true, 2), MakeContour(1, false, 3)}};
  NewExample second{.source = "silhouette", .contours = {MakeContour(0, true, 4)}};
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

  // Into a store of the other kind, too: a bundle does not depend on the back end.
  auto other = MustOpen(GetParam() == Backend::kSqliteMemory ? NewPostgresLocation() : ":memory:");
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

TEST_P(StoreContractTest, ExportedClassImportsWholeIntoAFreshStoreOfTheSameKind) {
  const ClassInfo cup = MustCreate("cup");
  NewExample e;
  e.source = "scan";
  e.contours = {MakeContour(0, true, 1), MakeContour(1, false, 2)};
  ASSERT_TRUE(store_->AddExamples(cup.id, {e}).ok());
  ASSERT_TRUE(store_->AddStereoExamples(cup.id, {MakeStereoExample(0.12, 2)}).ok());
  ASSERT_TRUE(store_->SaveModel(ModelFor(cup)).ok());
  ASSERT_TRUE(store_->SaveModel(ModelFor(cup)).ok());
  Result<ClassBundle> bundle = store_->ExportClass("cup");
  ASSERT_TRUE(bundle.ok()) << bundle.status().ToString();
  EXPECT_EQ(bundle->exported_version, 2);
  ASSERT_EQ(bundle->examples.size(), 1u);
  ASSERT_EQ(bundle->examples[0].contours.size(), 2u);
  ASSERT_TRUE(bundle->model.has_value());

  std::unique_ptr<ModelStore> other = MustOpen(NewLocation());
  ASSERT_NE(other, nullptr);
  Result<ClassInfo> imported = other->ImportClass(*bundle);
  ASSERT_TRUE(imported.ok()) << imported.status().ToString();
  EXPECT_EQ(imported->name, "cup");
  EXPECT_EQ(imported->active_version, 1);  // the bundle's model is the new store's first
  EXPECT_EQ(imported->num_examples, 1);
  EXPECT_EQ(imported->num_stereo_examples, 1);
  Result<std::vector<StoredContour>> contours = other->LoadContours(imported->id);
  ASSERT_TRUE(contours.ok());
  ASSERT_EQ(contours->size(), 2u);
  for (int i = 0; i < 2; ++i) ExpectSameContour(e.contours[i], (*contours)[i]);
  ExpectSameModel(TrainedModel().model, other->LoadActiveModels()->front().descriptors[0]);

  EXPECT_EQ(other->ImportClass(*bundle).status().code(), StatusCode::kAlreadyExists);
  ClassBundle bad = *bundle;
  bad.name = "mug";
  bad.examples[0].contours[1].points.clear();
  EXPECT_EQ(other->ImportClass(bad).status().code(), StatusCode::kInvalidArgument);
  bad = *bundle;
  bad.name = "mug";
  bad.model->descriptors.push_back(bad.model->descriptors[0]);
  EXPECT_EQ(other->ImportClass(bad).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(other->ListClasses()->size(), 1u);
}

TEST_P(StoreContractTest, ImportWithABadPartStoresNothing) {
  const ClassInfo cup = MustCreate("cup");
  ASSERT_TRUE(store_
                  ->AddExamples(
                      cup.id, {NewExample{.source = "scan", .contours = {MakeContour(0, true, 2)}}})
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

INSTANTIATE_TEST_SUITE_P(Backends, StoreContractTest,
                         ::testing::Values(Backend::kSqliteMemory, Backend::kSqliteFile,
                                           Backend::kPostgres),
                         [](const ::testing::TestParamInfo<Backend>& info) {
                           return BackendName(info.param);
                         });

}  // namespace
}  // namespace silhouette
