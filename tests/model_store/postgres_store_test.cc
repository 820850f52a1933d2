// What only PostgresStore does, against a real PostgreSQL server: byte order under any
// collation, writes failing halfway inside the server, its schema's migrations, DataLoss
// for rows damaged behind its back, and Backup/Restore pointing to pg_dump. The contract
// it shares with SqliteStore: store_contract_test.cc. Replicas, generation, leases and
// connections: postgres_replicas_test.cc.
#include "model_store/postgres/postgres_store.h"

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "tests/model_store/postgres_test_support.h"
#include "tests/model_store/store_test_data.h"

namespace silhouette {
namespace {

using testing::ExpectCalibrationRoundTrip;
using testing::ExpectSameContour;
using testing::ExpectSameModel;
using testing::ExpectVersionLifecycle;
using testing::MakeContour;
using testing::MakeStereoExample;
using testing::ModelFor;
using testing::MustOpenPostgres;
using testing::PostgresStoreTest;
using testing::RawPg;
using testing::TrainedModel;

// Row counts of every content table, to show that a refused call stored nothing.
std::string CountRows(RawPg& raw) {
  std::string counts;
  for (const char* table : {"classes", "examples", "example_contours", "contour_features", "models",
                            "eigenspaces", "stereo_examples", "training_leases"}) {
    counts += std::string(table) + "=" +
              std::to_string(raw.Int(std::string("SELECT count(*) FROM ") + table)) + " ";
  }
  return counts;
}

// The test server's databases sort in C order anyway: give the column an ICU collation
// (case-insensitive first) to show that the list does not depend on it.
TEST_F(PostgresStoreTest, ListIsInByteOrderWhateverTheCollation) {
  RawPg raw(conninfo_);
  ASSERT_EQ(raw.Int("SELECT count(*) FROM pg_collation WHERE collname = 'und-x-icu'"), 1)
      << "this PostgreSQL has no ICU collations";
  raw.Exec("ALTER TABLE classes ALTER COLUMN name TYPE TEXT COLLATE \"und-x-icu\"");
  for (const char* name : {"table", "Zebra", "chair", "Chair"}) MustCreate(name);
  Result<std::vector<ClassInfo>> all = store_->ListClasses();
  ASSERT_TRUE(all.ok()) << all.status().ToString();
  std::vector<std::string> names;
  for (const ClassInfo& c : *all) names.push_back(c.name);
  EXPECT_EQ(names, (std::vector<std::string>{"Chair", "Zebra", "chair", "table"}));
}

// A trigger makes a write fail halfway, after its first rows are in: the transaction
// must take them all back, and the generation with them.
TEST_F(PostgresStoreTest, ForcedFailureMidWriteChangesNothing) {
  const ClassInfo chair = MustCreate("chair");
  ASSERT_EQ(*store_->SaveModel(ModelFor(chair)), 1);
  NewExample e;
  e.source = "scan";
  e.contours = {MakeContour(0, true, 1), MakeContour(1, false, 2)};
  ASSERT_TRUE(store_->AddExamples(chair.id, {e}).ok());
  RawPg raw(conninfo_);
  raw.Exec(
      "CREATE FUNCTION forced_failure() RETURNS trigger LANGUAGE plpgsql AS "
      "$$ BEGIN RAISE EXCEPTION 'forced failure'; END $$");
  raw.Exec(
      "CREATE TRIGGER fail_eigenspace BEFORE INSERT ON eigenspaces "
      "FOR EACH ROW EXECUTE FUNCTION forced_failure()");
  // Features of the first two contours a later call adds pass, the third's fail.
  raw.Exec(
      "CREATE FUNCTION late_feature_failure() RETURNS trigger LANGUAGE plpgsql AS $$ BEGIN "
      "IF NEW.contour_id > (SELECT min(id) FROM example_contours) + 3 THEN "
      "RAISE EXCEPTION 'forced failure'; END IF; RETURN NEW; END $$");
  raw.Exec(
      "CREATE TRIGGER fail_feature BEFORE INSERT ON contour_features "
      "FOR EACH ROW EXECUTE FUNCTION late_feature_failure()");
  const std::string before = CountRows(raw);
  const int64_t generation = *store_->ChangeGeneration();

  Result<int64_t> failed = store_->SaveModel(ModelFor(chair));
  ASSERT_FALSE(failed.ok());
  EXPECT_NE(failed.status().message().find("forced failure"), std::string::npos)
      << failed.status().ToString();
  EXPECT_FALSE(store_->AddExamples(chair.id, {e, e}).ok());  // fails on the second example
  EXPECT_EQ(CountRows(raw), before);
  EXPECT_EQ(*store_->ChangeGeneration(), generation);
  EXPECT_EQ(store_->GetClass("chair")->active_version, 1);
  EXPECT_EQ(store_->LoadActiveModels()->front().version, 1);

  raw.Exec("DROP TRIGGER fail_eigenspace ON eigenspaces");
  EXPECT_EQ(*store_->SaveModel(ModelFor(chair)), 2);  // the failed save used no version
}

// Each case damages one column through a plain connection, in a database of its own;
// loading must report DataLoss naming table, row and column, never crash.
// A database of schema 2 (before the region scale) migrates on open: its stereo rows keep
// their scales, with region scale 0, and new rows keep theirs.
TEST_F(PostgresStoreTest, MigratesASchemaTwoDatabaseKeepingItsStereoRows) {
  const ClassInfo cup = MustCreate("cup");
  ASSERT_TRUE(store_->AddStereoExamples(cup.id, {MakeStereoExample(0.12, 1)}).ok());
  {
    RawPg raw(conninfo_);
    raw.Exec("ALTER TABLE stereo_examples DROP COLUMN region_silhouette_scale_m");
    raw.Exec("UPDATE schema_meta SET version = 2");
  }
  std::unique_ptr<PostgresStore> migrated = MustOpenPostgres(conninfo_);
  ASSERT_NE(migrated, nullptr);
  StereoExample measured = MakeStereoExample(0.12, 1);
  measured.region_silhouette_scale_m = 0.1;
  ASSERT_TRUE(migrated->AddStereoExamples(cup.id, {measured}).ok());
  Result<std::vector<StereoSignature>> sigs = migrated->LoadStereoSignatures();
  ASSERT_TRUE(sigs.ok()) << sigs.status().ToString();
  ASSERT_EQ(sigs->size(), 1u);
  ASSERT_EQ((*sigs)[0].examples.size(), 2u);
  EXPECT_EQ((*sigs)[0].examples[0].silhouette_scale_m, 1.25 * 0.12);
  EXPECT_EQ((*sigs)[0].examples[0].region_silhouette_scale_m, 0);
  EXPECT_EQ((*sigs)[0].examples[1].region_silhouette_scale_m, 0.1);
  RawPg raw(conninfo_);
  EXPECT_EQ(raw.Int("SELECT version FROM schema_meta"), PostgresStore::kSchemaVersion);
}

TEST_F(PostgresStoreTest, DamagedRowsAreDataLossNamingTableRowAndColumn) {
  enum class Load { kModels, kContours, kStereo };
  struct Case {
    const char* sql;  // %ID% is replaced by the row's id
    const char* expected;
    Load load;
  };
  const std::vector<Case> cases = {
      {"UPDATE models SET feature_mean = '\\x0102' WHERE id = %ID%",
       "models row %ID% column feature_mean", Load::kModels},
      {"UPDATE models SET feature_scale = '' WHERE id = %ID%", "column feature_scale",
       Load::kModels},
      {"UPDATE models SET kernel = 7 WHERE id = %ID%", "column kernel", Load::kModels},
      {"UPDATE models SET descriptor = 42 WHERE id = %ID%", "column descriptor", Load::kModels},
      {"UPDATE models SET svm = 'not yaml {' WHERE id = %ID%", "column svm", Load::kModels},
      {"UPDATE eigenspaces SET basis = substring(basis FROM 9) WHERE model_id = %ID%",
       "eigenspaces row %ID% column basis", Load::kModels},
      {"UPDATE eigenspaces SET rows = 1000000000 WHERE model_id = %ID%",
       "eigenspaces row %ID% column basis", Load::kModels},
      {"UPDATE eigenspaces SET singular_values = '\\x000000000000f87f'::bytea || "
       "substring(singular_values FROM 9) WHERE model_id = %ID%",
       "eigenspaces row %ID% column singular_values", Load::kModels},
      {"UPDATE example_contours SET points = '\\x010203' WHERE id = %ID%",
       "example_contours row %ID% column points", Load::kContours},
      {"UPDATE contour_features SET dims = dims + 1 WHERE contour_id = %ID%", "column vector",
       Load::kContours},
      {"UPDATE contour_features SET descriptor = 9 WHERE contour_id = %ID%", "column descriptor",
       Load::kContours},
      {"UPDATE stereo_examples SET colours = '\\x00' WHERE id = %ID%",
       "stereo_examples row %ID% column colours", Load::kStereo},
      {"UPDATE stereo_examples SET boundary = '\\x0102030405' WHERE id = %ID%",
       "stereo_examples row %ID% column boundary", Load::kStereo},
  };
  for (const Case& c : cases) {
    const std::string conninfo = NewDatabase();
    std::unique_ptr<PostgresStore> store = MustOpenPostgres(conninfo);
    ASSERT_NE(store, nullptr);
    const ClassInfo chair = *store->CreateClass("chair", "");
    NewExample e;
    e.source = "scan";
    e.contours = {MakeContour(0, true, 1)};
    ASSERT_TRUE(store->AddExamples(chair.id, {e}).ok());
    ASSERT_TRUE(store->SaveModel(ModelFor(chair)).ok());
    ASSERT_TRUE(store->AddStereoExamples(chair.id, {MakeStereoExample(0.2, 1)}).ok());
    RawPg raw(conninfo);
    const char* table = c.load == Load::kModels     ? "models"
                        : c.load == Load::kContours ? "example_contours"
                                                    : "stereo_examples";
    const std::string id = std::to_string(raw.Int(std::string("SELECT id FROM ") + table));
    const auto with_id = [&](std::string s) {
      for (size_t at; (at = s.find("%ID%")) != std::string::npos;) s.replace(at, 4, id);
      return s;
    };
    raw.Exec(with_id(c.sql));
    const Status status = c.load == Load::kModels     ? store->LoadActiveModels().status()
                          : c.load == Load::kContours ? store->LoadContours(chair.id).status()
                                                      : store->LoadStereoSignatures().status();
    EXPECT_EQ(status.code(), StatusCode::kDataLoss) << c.sql << ": " << status.ToString();
    EXPECT_NE(status.message().find(with_id(c.expected)), std::string::npos)
        << c.sql << ": " << status.message();
  }
}

TEST_F(PostgresStoreTest, BackupAndRestoreAreUnimplementedPointingToPgDump) {
  const Status backup = store_->BackupTo("/tmp/never-written.db");
  EXPECT_EQ(backup.code(), StatusCode::kUnimplemented);
  EXPECT_NE(backup.message().find("pg_dump"), std::string::npos) << backup.message();
  const Status restore = store_->RestoreFrom("/tmp/never-read.db");
  EXPECT_EQ(restore.code(), StatusCode::kUnimplemented);
  EXPECT_NE(restore.message().find("pg_restore"), std::string::npos) << restore.message();
}

}  // namespace
}  // namespace silhouette
