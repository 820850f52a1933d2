// PostgresStore as several server replicas use it: stores on one database see each
// other's writes, the change generation and its NOTIFY, training leases on the
// database's clock, migrations racing on an empty database, lock timeouts, lost
// connections and a server that is gone; and OpenModelStore's choice of back end.
#include <atomic>
#include <chrono>
#include <latch>
#include <string>
#include <thread>
#include <vector>

#include "model_store/postgres/postgres_store.h"
#include "model_store/sqlite/sqlite_store.h"
#include "tests/model_store/postgres_test_support.h"
#include "tests/model_store/store_test_data.h"

namespace silhouette {
namespace {

using namespace std::chrono_literals;
using testing::MakeContour;
using testing::MakeStereoExample;
using testing::ModelFor;
using testing::MustOpenPostgres;
using testing::PostgresStoreTest;
using testing::RawPg;

TEST_F(PostgresStoreTest, TwoStoresOnOneDatabaseSeeEachOthersWrites) {
  std::unique_ptr<PostgresStore> b = MustOpenPostgres(conninfo_);
  ASSERT_NE(b, nullptr);
  const ClassInfo cup = MustCreate("cup");
  NewExample e;
  e.source = "scan";
  e.contours = {MakeContour(0, true, 1), MakeContour(0, false, 2)};
  ASSERT_TRUE(store_->AddExamples(cup.id, {e}).ok());
  ASSERT_TRUE(store_->SaveModel(ModelFor(cup)).ok());
  ASSERT_TRUE(store_->AddStereoExamples(cup.id, {MakeStereoExample(0.1, 1)}).ok());

  Result<ClassInfo> seen = b->GetClass("cup");
  ASSERT_TRUE(seen.ok()) << seen.status().ToString();
  EXPECT_EQ(seen->id, cup.id);
  EXPECT_EQ(seen->num_examples, 1);
  EXPECT_EQ(seen->active_version, 1);
  EXPECT_EQ(seen->num_stereo_examples, 1);
  EXPECT_EQ(b->LoadContours(cup.id)->size(), 2u);
  EXPECT_EQ(b->LoadActiveModels()->size(), 1u);
  EXPECT_EQ(b->LoadStereoSignatures()->size(), 1u);

  // And back: b's writes show in the first store.
  const int64_t contour = b->LoadContours(cup.id)->front().id;
  ASSERT_TRUE(b->AddFeatures({{contour, DescriptorKind::kZernike, FeatureVector::Ones(5)}}).ok());
  EXPECT_EQ(store_->LoadContours(cup.id)->front().features.count(DescriptorKind::kZernike), 1u);
  EXPECT_EQ(*b->SaveModel(ModelFor(cup)), 2);
  EXPECT_EQ(store_->GetClass("cup")->active_version, 2);
  ASSERT_TRUE(b->DeleteClass("cup").ok());
  EXPECT_EQ(store_->GetClass("cup").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->DeleteClass("cup").code(), StatusCode::kNotFound);
}

TEST_F(PostgresStoreTest, ChangeGenerationMovesOnEveryContentWriteAndNotifiesOnCommit) {
  std::unique_ptr<PostgresStore> b = MustOpenPostgres(conninfo_);
  ASSERT_NE(b, nullptr);
  RawPg listener(conninfo_);
  listener.Exec("LISTEN silhouette_models");
  int64_t last = *b->ChangeGeneration();
  // Each write through the store must show in b's generation and reach the listener.
  const auto expect_moved = [&](const char* what) {
    Result<int64_t> now = b->ChangeGeneration();
    ASSERT_TRUE(now.ok()) << now.status().ToString();
    EXPECT_GT(*now, last) << what;
    last = *now;
    EXPECT_TRUE(listener.WaitForNotification("silhouette_models", 10s)) << what;
  };
  const ClassInfo cup = MustCreate("cup");
  expect_moved("CreateClass");
  NewExample example;
  example.source = "scan";
  example.contours = {MakeContour(0, true, 2), MakeContour(0, false, 3)};
  ASSERT_TRUE(store_->AddExamples(cup.id, {example}).ok());
  expect_moved("AddExamples");
  const int64_t contour_id = store_->LoadContours(cup.id)->front().id;
  ASSERT_TRUE(
      store_->AddFeatures({{contour_id, DescriptorKind::kZernike, FeatureVector::Ones(4)}}).ok());
  expect_moved("AddFeatures");
  ASSERT_TRUE(store_->SaveModel(ModelFor(cup)).ok());
  expect_moved("SaveModel");
  ASSERT_TRUE(store_->AddStereoExamples(cup.id, {MakeStereoExample(0.1, 1)}).ok());
  expect_moved("AddStereoExamples");
  Result<ClassBundle> bundle = store_->ExportClass("cup");
  ASSERT_TRUE(bundle.ok());
  bundle->name = "mug";
  ASSERT_TRUE(store_->ImportClass(*bundle).ok());
  expect_moved("ImportClass");

  // Neither leases, nor reads, nor refused writes change it or notify.
  ASSERT_TRUE(store_->AcquireTrainingLease(cup.id, "replica-a", 60000).ok());
  ASSERT_TRUE(store_->AcquireTrainingLease(cup.id, "replica-a", 60000).ok());
  ASSERT_TRUE(store_->ReleaseTrainingLease(cup.id, "replica-a").ok());
  ASSERT_TRUE(store_->ListClasses().ok());
  ASSERT_TRUE(store_->LoadActiveModels().ok());
  EXPECT_FALSE(store_->CreateClass("cup", "again").ok());
  EXPECT_FALSE(store_->AddExamples(cup.id + 100, {example}).ok());
  EXPECT_EQ(*b->ChangeGeneration(), last);

  ASSERT_TRUE(store_->DeleteClass("cup").ok());
  // Notifications arrive in commit order: had any call above notified, it would be
  // consumed here before DeleteClass's.
  int notifications = 0;
  EXPECT_TRUE(listener.WaitForNotification("silhouette_models", 10s, &notifications));
  EXPECT_EQ(notifications, 1);
  Result<int64_t> now = b->ChangeGeneration();
  ASSERT_TRUE(now.ok());
  EXPECT_GT(*now, last);
}

TEST_F(PostgresStoreTest, TrainingLeaseIsExclusiveRenewableAndExpires) {
  std::unique_ptr<PostgresStore> b = MustOpenPostgres(conninfo_);
  ASSERT_NE(b, nullptr);
  const int64_t cup = MustCreate("cup").id;
  const int64_t lamp = MustCreate("lamp").id;

  ASSERT_TRUE(store_->AcquireTrainingLease(cup, "replica-a", 60000).ok());
  const Status held = b->AcquireTrainingLease(cup, "replica-b", 60000);
  EXPECT_EQ(held.code(), StatusCode::kFailedPrecondition) << held.ToString();
  EXPECT_EQ(held.message(), "class id " + std::to_string(cup) + " is being trained by 'replica-a'");
  // Another class is free; the holder renews its own lease, from any connection.
  EXPECT_TRUE(b->AcquireTrainingLease(lamp, "replica-b", 60000).ok());
  EXPECT_TRUE(b->AcquireTrainingLease(cup, "replica-a", 60000).ok());
  // Someone else's release leaves the lease in place; the holder's frees it.
  ASSERT_TRUE(b->ReleaseTrainingLease(cup, "replica-b").ok());
  EXPECT_EQ(b->AcquireTrainingLease(cup, "replica-b", 60000).code(),
            StatusCode::kFailedPrecondition);
  ASSERT_TRUE(store_->ReleaseTrainingLease(cup, "replica-a").ok());
  EXPECT_TRUE(b->AcquireTrainingLease(cup, "replica-b", 60000).ok());
  EXPECT_EQ(store_->AcquireTrainingLease(cup, "replica-a", 60000).code(),
            StatusCode::kFailedPrecondition);

  // The lease of a replica that died (never released) expires on the database's clock:
  // its expiry moved to a millisecond ago there, rather than waited for.
  RawPg raw(conninfo_);
  raw.Exec(
      "UPDATE training_leases SET expires_unix_ms = "
      "(extract(epoch FROM clock_timestamp()) * 1000)::bigint - 1 WHERE class_id = " +
      std::to_string(cup));
  EXPECT_TRUE(store_->AcquireTrainingLease(cup, "replica-a", 60000).ok());
  EXPECT_EQ(raw.Int("SELECT count(*) FROM training_leases WHERE owner = 'replica-a' AND "
                    "expires_unix_ms > (extract(epoch FROM clock_timestamp()) * 1000)::bigint "
                    "+ 50000"),
            1);

  // Deleting the class drops its lease; unknown classes are refused.
  ASSERT_TRUE(store_->DeleteClass("cup").ok());
  EXPECT_EQ(raw.Int("SELECT count(*) FROM training_leases WHERE class_id = " + std::to_string(cup)),
            0);
  EXPECT_EQ(store_->AcquireTrainingLease(cup, "replica-a", 60000).code(), StatusCode::kNotFound);
  EXPECT_TRUE(store_->ReleaseTrainingLease(cup, "replica-a").ok());  // nothing to release
}

TEST_F(PostgresStoreTest, OneOfManyReplicasRacingForALeaseGetsIt) {
  constexpr int kReplicas = 4;
  const int64_t cup = MustCreate("cup").id;
  std::vector<std::unique_ptr<PostgresStore>> stores;
  for (int i = 0; i < kReplicas; ++i) {
    stores.push_back(MustOpenPostgres(conninfo_));
    ASSERT_NE(stores.back(), nullptr);
  }
  std::latch start(kReplicas);
  std::vector<Status> results(kReplicas);
  std::vector<std::thread> threads;
  for (int i = 0; i < kReplicas; ++i) {
    threads.emplace_back([&, i] {
      start.arrive_and_wait();
      results[i] = stores[i]->AcquireTrainingLease(cup, "replica-" + std::to_string(i), 60000);
    });
  }
  for (std::thread& t : threads) t.join();
  int winners = 0;
  for (const Status& s : results) {
    if (s.ok()) {
      ++winners;
    } else {
      EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition) << s.ToString();
    }
  }
  EXPECT_EQ(winners, 1);
}

TEST_F(PostgresStoreTest, ThreeStoresOpeningAnEmptyDatabaseAtOnceAllSucceed) {
  for (int round = 0; round < 3; ++round) {
    const std::string conninfo = NewDatabase();
    ASSERT_FALSE(conninfo.empty());
    constexpr int kReplicas = 3;
    std::latch start(kReplicas);
    std::vector<Result<std::unique_ptr<PostgresStore>>> opened;
    for (int i = 0; i < kReplicas; ++i) opened.emplace_back(Status::Internal("not opened"));
    std::vector<std::thread> threads;
    for (int i = 0; i < kReplicas; ++i) {
      threads.emplace_back([&, i] {
        start.arrive_and_wait();
        opened[i] = PostgresStore::Open(conninfo);
      });
    }
    for (std::thread& t : threads) t.join();
    for (int i = 0; i < kReplicas; ++i) {
      ASSERT_TRUE(opened[i].ok()) << "replica " << i << ": " << opened[i].status().ToString();
      EXPECT_TRUE((*opened[i])->CreateClass("class" + std::to_string(i), "").ok());
    }
    RawPg raw(conninfo);
    EXPECT_EQ(raw.Int("SELECT count(*) FROM schema_meta"), 1);
    EXPECT_EQ(raw.Int("SELECT version FROM schema_meta"), PostgresStore::kSchemaVersion);
    EXPECT_EQ(raw.Int("SELECT count(*) FROM store_generation"), 1);
    EXPECT_EQ(raw.Int("SELECT value FROM store_generation"), kReplicas);
    EXPECT_EQ((*opened[0])->ListClasses()->size(), static_cast<size_t>(kReplicas));
  }
}

TEST_F(PostgresStoreTest, WriteWaitingPastTheLockTimeoutIsUnavailable) {
  PostgresStore::Params params;
  params.lock_timeout_ms = 100;
  std::unique_ptr<PostgresStore> store = MustOpenPostgres(conninfo_, params);
  ASSERT_NE(store, nullptr);
  RawPg raw(conninfo_);
  raw.Exec("BEGIN");
  raw.Exec("UPDATE store_generation SET value = value");  // holds the row writes queue on
  const Result<ClassInfo> blocked = store->CreateClass("chair", "");
  EXPECT_EQ(blocked.status().code(), StatusCode::kUnavailable) << blocked.status().ToString();
  EXPECT_TRUE(store->ListClasses().ok());  // reads do not wait
  raw.Exec("COMMIT");
  EXPECT_TRUE(store->CreateClass("chair", "").ok());
}

TEST_F(PostgresStoreTest, ReconnectsOnceAfterTheConnectionWasCut) {
  PostgresStore::Params params;
  params.application_name = "silhouette-cut-me";
  std::unique_ptr<PostgresStore> store = MustOpenPostgres(conninfo_, params);
  ASSERT_NE(store, nullptr);
  ASSERT_TRUE(store->CreateClass("chair", "").ok());
  for (int cut = 0; cut < 2; ++cut) {  // a second cut is survived as well as the first
    RawPg raw(conninfo_);
    EXPECT_EQ(raw.Int("SELECT count(*) FROM (SELECT pg_terminate_backend(pid) FROM "
                      "pg_stat_activity WHERE application_name = 'silhouette-cut-me') t"),
              1);
    Result<std::vector<ClassInfo>> classes = store->ListClasses();
    ASSERT_TRUE(classes.ok()) << "after cut " << cut << ": " << classes.status().ToString();
    EXPECT_EQ(classes->size(), 1u);
  }
  EXPECT_TRUE(store->CreateClass("table", "").ok());
}

TEST_F(PostgresStoreTest, SettingsInTheConninfoWinOverParams) {
  PostgresStore::Params params;
  params.application_name = "from-params";
  std::unique_ptr<PostgresStore> store =
      MustOpenPostgres(conninfo_ + "?application_name=from-uri", params);
  ASSERT_NE(store, nullptr);
  RawPg raw(conninfo_);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM pg_stat_activity WHERE application_name = 'from-uri'"),
            1);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM pg_stat_activity WHERE application_name = 'from-params'"),
            0);
}

TEST(PostgresServerGoneTest, CallsAndOpenAreUnavailableNamingNoPassword) {
  Result<std::unique_ptr<testing::PostgresServer>> server = testing::PostgresServer::Start();
  ASSERT_TRUE(server.ok()) << server.status().ToString();
  Result<std::string> conninfo = (*server)->CreateDatabase("gone");
  ASSERT_TRUE(conninfo.ok()) << conninfo.status().ToString();
  PostgresStore::Params params;
  params.connect_timeout_s = 2;
  std::unique_ptr<PostgresStore> store = MustOpenPostgres(*conninfo, params);
  ASSERT_NE(store, nullptr);
  ASSERT_TRUE(store->CreateClass("chair", "").ok());
  (*server)->Stop();

  // The one reconnect fails too: Unavailable, for reads and writes alike.
  EXPECT_EQ(store->ListClasses().status().code(), StatusCode::kUnavailable);
  EXPECT_EQ(store->CreateClass("table", "").status().code(), StatusCode::kUnavailable);
  EXPECT_EQ(store->ChangeGeneration().status().code(), StatusCode::kUnavailable);

  const std::string with_password =
      "postgresql://postgres:s3cret-word@127.0.0.1:" + std::to_string((*server)->port()) + "/gone";
  Result<std::unique_ptr<PostgresStore>> refused = PostgresStore::Open(with_password, params);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kUnavailable) << refused.status().ToString();
  EXPECT_NE(refused.status().message().find("127.0.0.1"), std::string::npos);
  EXPECT_EQ(refused.status().message().find("s3cret-word"), std::string::npos)
      << refused.status().message();
}

TEST_F(PostgresStoreTest, NewerSchemaOrForeignTablesAreRefusedAndLeftUntouched) {
  RawPg raw(conninfo_);
  raw.Exec("UPDATE schema_meta SET version = 99");
  Result<std::unique_ptr<PostgresStore>> newer = PostgresStore::Open(conninfo_);
  EXPECT_EQ(newer.status().code(), StatusCode::kFailedPrecondition) << newer.status().ToString();
  EXPECT_NE(newer.status().message().find("newer"), std::string::npos);
  EXPECT_EQ(raw.Int("SELECT version FROM schema_meta"), 99);

  const std::string foreign = NewDatabase();
  RawPg other(foreign);
  other.Exec("CREATE TABLE classes (x INTEGER)");
  Result<std::unique_ptr<PostgresStore>> refused = PostgresStore::Open(foreign);
  EXPECT_EQ(refused.status().code(), StatusCode::kFailedPrecondition)
      << refused.status().ToString();
  EXPECT_NE(refused.status().message().find("not a silhouette store"), std::string::npos);
  EXPECT_EQ(other.Int("SELECT count(*) FROM pg_class WHERE relname = 'schema_meta'"), 0);
  EXPECT_EQ(other.Int("SELECT count(*) FROM pg_class WHERE relname = 'models'"), 0);

  // Reopening a current store changes nothing and keeps the data.
  raw.Exec("UPDATE schema_meta SET version = " + std::to_string(PostgresStore::kSchemaVersion));
  MustCreate("chair");
  std::unique_ptr<PostgresStore> again = MustOpenPostgres(conninfo_);
  ASSERT_NE(again, nullptr);
  EXPECT_EQ(again->ListClasses()->size(), 1u);
}

TEST_F(PostgresStoreTest, OpenModelStorePicksTheBackEndByTheLocation) {
  for (const std::string scheme : {"postgresql://", "postgres://"}) {
    const std::string location = scheme + conninfo_.substr(conninfo_.find("://") + 3);
    Result<std::unique_ptr<ModelStore>> store = OpenModelStore(location);
    ASSERT_TRUE(store.ok()) << location << ": " << store.status().ToString();
    EXPECT_NE(dynamic_cast<PostgresStore*>(store->get()), nullptr) << location;
  }
  Result<std::unique_ptr<ModelStore>> sqlite = OpenModelStore(":memory:");
  ASSERT_TRUE(sqlite.ok()) << sqlite.status().ToString();
  EXPECT_NE(dynamic_cast<SqliteStore*>(sqlite->get()), nullptr);
  // A location that is neither is a SQLite path, with SQLite's errors.
  EXPECT_EQ(OpenModelStore("").status().code(), StatusCode::kInvalidArgument);
}

TEST(PostgresParamsTest, ValidateNamesTheBadField) {
  PostgresStore::Params p;
  EXPECT_TRUE(p.Validate().ok());
  p.connect_timeout_s = -1;
  EXPECT_NE(p.Validate().message().find("connect_timeout_s"), std::string::npos);
  p = {};
  p.lock_timeout_ms = -5;
  EXPECT_NE(p.Validate().message().find("lock_timeout_ms"), std::string::npos);
  p = {};
  p.application_name = "tab\there";
  EXPECT_NE(p.Validate().message().find("application_name"), std::string::npos);
  EXPECT_EQ(PostgresStore::Open("", {}).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace silhouette
