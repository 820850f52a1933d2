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

TEST_F(FileStoreTest, IntegrityCheckPassesAfterWritesAndADelete) {
  auto store = MustOpen(path());
  ASSERT_NE(store, nullptr);
  const ClassInfo chair = *store->CreateClass("chair", "");
  NewExample e;
  e.source = "scan";
  e.contours = {Contour(0, true, 1)};
  ASSERT_TRUE(store->AddExamples(chair.id, {e}).ok());
  ASSERT_TRUE(store->SaveModel(ModelFor(chair)).ok());
  ASSERT_TRUE(store->DeleteClass("chair").ok());
  ASSERT_TRUE(store->CreateClass("table", "").ok());
  const Status integrity = store->CheckIntegrity();
  EXPECT_TRUE(integrity.ok()) << integrity.ToString();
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

}  // namespace
}  // namespace silhouette
