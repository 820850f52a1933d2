// PostgresStore against a real PostgreSQL server: the ModelStore contract as
// sqlite_store_test.cc checks it for SqliteStore (round trips bit for bit, error codes
// and the fields they name, all-or-nothing writes, cascades, DataLoss for damaged rows).
// Replicas, generation, leases, migrations and connections: postgres_replicas_test.cc.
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

TEST_F(PostgresStoreTest, CreateListGetDelete) {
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

TEST_F(PostgresStoreTest, DuplicateNameIsAlreadyExistsAndKeepsTheFirst) {
  MustCreate("chair");
  Result<ClassInfo> again = store_->CreateClass("chair", "other");
  EXPECT_EQ(again.status().code(), StatusCode::kAlreadyExists);
  EXPECT_EQ(again.status().message(), "class.name: 'chair' already exists");
  EXPECT_EQ(store_->GetClass("chair")->description, "a chair");
  // The refused insert left no transaction open: the store goes on working.
  EXPECT_TRUE(store_->CreateClass("table", "").ok());
}

TEST_F(PostgresStoreTest, UnknownIsNotFound) {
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
TEST_F(PostgresStoreTest, BadInputIsRefusedNamingTheFieldAndStoresNothing) {
  const ClassInfo chair = MustCreate("chair");
  NewExample good;
  good.source = "scan";
  good.contours = {MakeContour(0, true, 1)};
  ASSERT_TRUE(store_->AddExamples(chair.id, {good}).ok());
  const int64_t contour = store_->LoadContours(chair.id)->front().id;
  RawPg raw(conninfo_);
  const std::string before = CountRows(raw);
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

  EXPECT_EQ(CountRows(raw), before);
  EXPECT_EQ(*store_->ChangeGeneration(), generation);
  EXPECT_EQ(store_->GetClass("chair")->active_version, 0);
}

TEST_F(PostgresStoreTest, AddExamplesRoundTrip) {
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
  for (int i = 0; i < 3; ++i) EXPECT_EQ((*back)[i].example_id, (*ids)[0]);
  EXPECT_EQ((*back)[3].example_id, (*ids)[1]);

  Result<ClassInfo> info = store_->GetClass("chair");
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->num_examples, 2);
  EXPECT_EQ(info->num_positive_contours, 2);
  EXPECT_EQ(info->num_negative_contours, 2);
}

TEST_F(PostgresStoreTest, AddFeaturesKeepsStoredVectors) {
  const ClassInfo chair = MustCreate("chair");
  NewExample e;
  e.source = "scan";
  e.contours = {MakeContour(0, true, 1), MakeContour(0, false, 2)};
  ASSERT_TRUE(store_->AddExamples(chair.id, {e}).ok());
  Result<std::vector<StoredContour>> stored = store_->LoadContours(chair.id);
  ASSERT_TRUE(stored.ok());
  const int64_t first = (*stored)[0].id, second = (*stored)[1].id;
  const FeatureVector hu = FeatureVector::LinSpaced(13, -1, 1);
  ASSERT_TRUE(store_
                  ->AddFeatures({{first, DescriptorKind::kGeometricHu, hu},
                                 {second, DescriptorKind::kGeometricHu, 2 * hu},
                                 {first, DescriptorKind::kEigenCss, FeatureVector::Ones(200)}})
                  .ok());
  Result<std::vector<StoredContour>> back = store_->LoadContours(chair.id);
  ASSERT_TRUE(back.ok());
  EXPECT_TRUE((*back)[0].features.at(DescriptorKind::kGeometricHu) == hu);
  EXPECT_TRUE((*back)[1].features.at(DescriptorKind::kGeometricHu) == 2 * hu);
  // The vector stored from the scan stays: ON CONFLICT DO NOTHING.
  EXPECT_TRUE((*back)[0].features.at(DescriptorKind::kEigenCss) ==
              e.contours[0].features.at(DescriptorKind::kEigenCss));

  // One unknown contour refuses the whole call, the good entry before it too.
  const Status missing =
      store_->AddFeatures({{first, DescriptorKind::kZernike, FeatureVector::Ones(42)},
                           {second + 1000, DescriptorKind::kZernike, FeatureVector::Ones(42)}});
  EXPECT_EQ(missing.code(), StatusCode::kNotFound);
  EXPECT_EQ(missing.message(),
            "features[1].contour_id: no contour " + std::to_string(second + 1000));
  EXPECT_EQ(store_->LoadContours(chair.id)->front().features.count(DescriptorKind::kZernike), 0u);
  EXPECT_TRUE(store_->AddFeatures({}).ok());
}

TEST_F(PostgresStoreTest, SavedModelsRoundTripBitForBitThroughAnotherConnection) {
  const ClassInfo chair = MustCreate("chair");
  const ClassInfo table = MustCreate("table");
  EXPECT_EQ(*store_->SaveModel(ModelFor(chair)), 1);
  EXPECT_EQ(*store_->SaveModel(ModelFor(chair)), 2);

  std::unique_ptr<PostgresStore> other = MustOpenPostgres(conninfo_);
  ASSERT_NE(other, nullptr);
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
  RawPg raw(conninfo_);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM models"), 2);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM eigenspaces"), 2);
  (void)table;
}

TEST_F(PostgresStoreTest, ModelCalibrationRoundTripsThroughAnotherConnection) {
  const ClassInfo chair = MustCreate("chair");
  std::unique_ptr<PostgresStore> other = MustOpenPostgres(conninfo_);
  ASSERT_NE(other, nullptr);
  ExpectCalibrationRoundTrip(*store_, *other, chair);
}

TEST_F(PostgresStoreTest, VersionsAreListedActivatedAndPrunedThroughAnotherConnection) {
  const ClassInfo chair = MustCreate("chair");
  std::unique_ptr<PostgresStore> other = MustOpenPostgres(conninfo_);
  ASSERT_NE(other, nullptr);
  ExpectVersionLifecycle(*store_, *other, chair);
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

TEST_F(PostgresStoreTest, DeleteCascadesToEverythingOfTheClass) {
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
  RawPg raw(conninfo_);
  EXPECT_EQ(CountRows(raw),
            "classes=1 examples=1 example_contours=2 contour_features=2 models=1 eigenspaces=1 "
            "stereo_examples=1 training_leases=1 ");
}

TEST_F(PostgresStoreTest, StereoExamplesRoundTripBesideRangeExamples) {
  const ClassInfo cup = MustCreate("cup");
  const ClassInfo chair = MustCreate("chair");
  MustCreate("lamp");  // no stereo examples: not a stereo signature
  Result<std::vector<int64_t>> ids =
      store_->AddStereoExamples(cup.id, {MakeStereoExample(0.12, 2), MakeStereoExample(0.125, 1)});
  ASSERT_TRUE(ids.ok()) << ids.status().ToString();
  EXPECT_EQ(ids->size(), 2u);
  ASSERT_TRUE(store_->AddStereoExamples(chair.id, {MakeStereoExample(0.9, 1)}).ok());
  StereoExample only_silhouette = MakeStereoExample(0.3, 1);
  only_silhouette.scale_m = 0;  // a smooth object: no curve-feature matches
  ASSERT_TRUE(store_->AddStereoExamples(chair.id, {only_silhouette}).ok());
  NewExample range;
  range.source = "scan";
  range.contours = {MakeContour(0, true, 1)};
  ASSERT_TRUE(store_->AddExamples(cup.id, {range}).ok());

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
  ASSERT_EQ((*sigs)[1].examples.size(), 2u);
  EXPECT_EQ((*sigs)[1].examples[1].scale_m, 0);
  EXPECT_EQ((*sigs)[1].examples[1].silhouette_scale_m, 1.25 * 0.3);

  Result<ClassInfo> info = store_->GetClass("cup");
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->num_stereo_examples, 2);
  EXPECT_EQ(info->num_examples, 1);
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

TEST_F(PostgresStoreTest, ExportedClassImportsWholeIntoAnotherDatabase) {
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

  std::unique_ptr<PostgresStore> other = MustOpenPostgres(NewDatabase());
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
