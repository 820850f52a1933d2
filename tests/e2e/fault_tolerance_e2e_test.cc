// Fault tolerance of the real server binary:
//  - crash safety: the server is killed with SIGKILL at random moments while a client
//    uploads examples and trains, 50 times on a SQLite file and 20 times on a throw-away
//    PostgreSQL database (one test body); after each kill every acknowledged example and
//    model version is in the store (read back through the store's own API; the SQLite
//    file also passes PRAGMA integrity_check), and the restarted server serves a model at
//    least as new as the last one a training acknowledged;
//  - the database crashing: PostgreSQL is killed (immediate shutdown) while a training
//    saves its model; the call fails with UNAVAILABLE, the server stays alive
//    (liveness) and NOT_SERVING, and once PostgreSQL has recovered on its data the
//    server is SERVING again with every acknowledged example, the version from before
//    the crash and nothing of the cut-off training, and trains again;
//  - retraining while serving: three clients recognise with two classes while both are
//    retrained at once; no request fails, and each answer comes from one model set the
//    server held. The server swaps a class in as its training saves it (TrainClass
//    trains one class), so an answer may pair one class's new model with the other's
//    old one, but never holds two versions of a class, and no two answers disagree on
//    which class was swapped in first. Answers that came before the trainings began are
//    the old set, answers to requests sent after both were acknowledged the new one;
//  - rolling back while serving: four clients recognise while ActivateVersion switches
//    the class to its first version and back (through the CLI); no request fails, every
//    answer comes from one version, and each activated version answers.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <future>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "model_store/model_store.h"
#include "proto/convert.h"
#include "silhouette/synth/demo_scenes.h"
#include "silhouette/v1/silhouette.grpc.pb.h"
#include "tests/e2e/server_process.h"
#include "tests/model_store/postgres_test_support.h"
#include "tests/testing/built_binary.h"
#include "tests/testing/postgres_server.h"

namespace silhouette {
namespace {

namespace fs = std::filesystem;
using grpc::health::v1::HealthCheckResponse;
using testing::HealthOf;
using testing::PostgresServer;
using testing::SecondsUntilHealth;
using testing::ServerProcess;

constexpr char kPerson[] = "person";
// The second class of the retraining test: the demo scenes' boxes and cylinders.
constexpr char kObstacle[] = "obstacle";

class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

// One AddExamples request per demo training scan, the person marked by its indices.
std::vector<v1::AddExamplesRequest> PersonExamples(int count, uint64_t seed) {
  Result<std::vector<DemoTrainingScan>> scans = MakeDemoTrainingScans(count, seed);
  EXPECT_TRUE(scans.ok()) << scans.status().ToString();
  std::vector<v1::AddExamplesRequest> out;
  if (!scans.ok()) return out;
  for (const DemoTrainingScan& scan : *scans) {
    v1::AddExamplesRequest req;
    req.set_class_name(kPerson);
    v1::ScanExample* ex = req.add_examples()->mutable_scan();
    ScanToProto(scan.scan, ex->mutable_scan());
    for (int k = 0; k < scan.scan.size(); ++k) {
      if (scan.marked[k]) ex->mutable_indices()->add_indices(k);
    }
    out.push_back(std::move(req));
  }
  return out;
}

// One AddExamples request per demo scene, its distractors (every object but the person)
// marked as obstacles, one instance each, by their labels.
std::vector<v1::AddExamplesRequest> ObstacleExamples(int count, uint64_t seed) {
  const SyntheticScanner scanner{SyntheticScanner::Params()};
  std::vector<v1::AddExamplesRequest> out;
  for (int i = 0; i < count; ++i) {
    const DemoScene demo = MakeDemoScene(i, seed);
    const Result<SyntheticScan> scanned = scanner.Capture(demo.scene, demo.scanner_pose, seed + i);
    EXPECT_TRUE(scanned.ok()) << scanned.status().ToString();
    if (!scanned.ok()) return out;
    v1::AddExamplesRequest req;
    req.set_class_name(kObstacle);
    v1::ScanExample* ex = req.add_examples()->mutable_scan();
    ScanToProto(scanned->scan, ex->mutable_scan());
    for (size_t k = 0; k < scanned->instance.size(); ++k) {
      const int32_t instance = scanned->instance[k];
      const bool marked =
          scanned->scan.valid[k] && instance > 0 && instance != demo.person_instance;
      ex->mutable_labels()->add_labels(marked ? instance : 0);
    }
    out.push_back(std::move(req));
  }
  return out;
}

std::chrono::system_clock::time_point In(int seconds) {
  return std::chrono::system_clock::now() + std::chrono::seconds(seconds);
}

struct Trained {
  grpc::Status status;
  int64_t version = 0;  // 0 when the call failed
};

// Trains `class_name` with one fast descriptor.
Trained TrainClass(v1::Models::Stub* models, const std::string& class_name = kPerson) {
  grpc::ClientContext ctx;
  ctx.set_deadline(In(120));
  v1::TrainClassRequest req;
  req.set_class_name(class_name);
  req.add_descriptors("geometric_hu");
  auto reader = models->TrainClass(&ctx, req);
  v1::TrainProgress progress;
  Trained out;
  while (reader->Read(&progress)) {
    if (progress.has_result()) out.version = progress.result().model_version();
  }
  out.status = reader->Finish();
  if (!out.status.ok()) out.version = 0;
  return out;
}

bool AddExample(v1::Models::Stub* models, const v1::AddExamplesRequest& req,
                std::vector<int64_t>* ids = nullptr) {
  grpc::ClientContext ctx;
  ctx.set_deadline(In(60));
  v1::AddExamplesResponse resp;
  if (!models->AddExamples(&ctx, req, &resp).ok()) return false;
  if (ids != nullptr) ids->insert(ids->end(), resp.example_ids().begin(), resp.example_ids().end());
  return true;
}

bool CreateClass(v1::Models::Stub* models, const std::string& name = kPerson) {
  grpc::ClientContext ctx;
  ctx.set_deadline(In(30));
  v1::CreateClassRequest create;
  create.set_name(name);
  v1::ClassInfo info;
  return models->CreateClass(&ctx, create, &info).ok();
}

Result<v1::ClassInfo> GetPerson(v1::Models::Stub* models) {
  grpc::ClientContext ctx;
  ctx.set_deadline(In(30));
  v1::GetClassRequest req;
  req.set_name(kPerson);
  v1::ClassInfo info;
  const grpc::Status s = models->GetClass(&ctx, req, &info);
  if (!s.ok()) return Status::Internal(s.error_message());
  return info;
}

// A scan of a demo scene to recognise (made once): `seed` 5, index 0, has a person the
// person model finds and obstacles the obstacle model finds.
const v1::RecognizeScanRequest& ProbeRequest() {
  static const v1::RecognizeScanRequest request = [] {
    const Result<std::vector<DemoTrainingScan>> probe = MakeDemoTrainingScans(1, /*seed=*/5);
    EXPECT_TRUE(probe.ok()) << probe.status().ToString();
    v1::RecognizeScanRequest recognize;
    if (probe.ok()) ScanToProto((*probe)[0].scan, recognize.mutable_scan());
    return recognize;
  }();
  return request;
}

// The versions of the probe's detections: one answer; a failed call gives a failure.
std::set<int64_t> ProbedVersions(const ServerProcess& server) {
  auto recognition = v1::Recognition::NewStub(server.Channel());
  grpc::ClientContext ctx;
  ctx.set_deadline(In(60));
  v1::RecognizeScanResponse resp;
  const grpc::Status s = recognition->RecognizeScan(&ctx, ProbeRequest(), &resp);
  EXPECT_TRUE(s.ok()) << s.error_message();
  std::set<int64_t> out;
  for (const auto& d : resp.detections()) out.insert(d.model_version());
  return out;
}

// What a store holds of "person", read through the store's own API (OpenModelStore)
// while no server has it open: the ids of its examples and its stored model versions.
struct StoredPerson {
  std::set<int64_t> example_ids;
  std::set<int64_t> versions;
};

Result<StoredPerson> ReadStoredPerson(const std::string& location) {
  SILHOUETTE_ASSIGN_OR_RETURN(const std::unique_ptr<ModelStore> store, OpenModelStore(location));
  SILHOUETTE_ASSIGN_OR_RETURN(const ClassInfo info, store->GetClass(kPerson));
  SILHOUETTE_ASSIGN_OR_RETURN(const std::vector<StoredContour> contours,
                              store->LoadContours(info.id));
  SILHOUETTE_ASSIGN_OR_RETURN(const std::vector<ModelVersion> versions,
                              store->ListVersions(info.id));
  StoredPerson out;
  // Every stored example has a contour (one of the marked object at least).
  for (const StoredContour& c : contours) out.example_ids.insert(c.example_id);
  for (const ModelVersion& v : versions) out.versions.insert(v.model.version);
  return out;
}

// Whether every acknowledged example id and model version is in `stored`.
::testing::AssertionResult HoldsAcknowledged(const StoredPerson& stored,
                                             const std::vector<int64_t>& acked_ids,
                                             const std::set<int64_t>& acked_versions) {
  for (int64_t id : acked_ids) {
    if (stored.example_ids.count(id) == 0) {
      return ::testing::AssertionFailure() << "acknowledged example " << id << " lost";
    }
  }
  for (int64_t v : acked_versions) {
    if (stored.versions.count(v) == 0) {
      return ::testing::AssertionFailure() << "acknowledged version " << v << " lost";
    }
  }
  return ::testing::AssertionSuccess();
}

// PRAGMA integrity_check of a store file no process has open.
std::string IntegrityCheck(const std::string& path) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    return "cannot open";
  }
  std::string result;
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &st, nullptr);
  while (st != nullptr && sqlite3_step(st) == SQLITE_ROW) {
    result += reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return result;
}

// The store a crash test runs the server on.
struct CrashedStore {
  std::string location;  // --store: a SQLite file or a PostgreSQL URI
  // What the store's own check of its files says, "ok" when sound, run while no server
  // has it open; beyond what reading it back shows (SQLite's integrity_check).
  std::function<std::string()> integrity_check = [] { return std::string("ok"); };
};

// The SIGKILL tests' body: `kills` times, a server on `store` is killed at a random
// moment while a client uploads examples and trains; after each kill, what was
// acknowledged before it must be in the store and the restarted server must serve it.
void KillWhileUploadingAndTraining(const CrashedStore& store, int kills) {
  const std::vector<v1::AddExamplesRequest> examples = PersonExamples(14, /*seed=*/5);
  ASSERT_EQ(examples.size(), 14u);
  // Every version is kept, so each acknowledged one can be looked for.
  const std::vector<std::string> flags = {"--no-seed-class", "--keep-versions", "1000000"};

  // Acknowledged so far: the ids of the examples the server stored (it answered OK), and
  // the versions trainings answered with. Each must be in the store after every kill.
  std::vector<int64_t> acked_ids;
  std::set<int64_t> acked_versions;
  {
    ServerProcess server(store.location, flags);
    ASSERT_TRUE(server.ok()) << server.log();
    auto models = v1::Models::NewStub(server.Channel());
    ASSERT_TRUE(CreateClass(models.get()));
    for (int i = 0; i < 8; ++i) ASSERT_TRUE(AddExample(models.get(), examples[i], &acked_ids));
    const int64_t first = TrainClass(models.get()).version;
    ASSERT_GT(first, 0);
    acked_versions.insert(first);
    server.Kill();
  }

  std::mt19937 rng(20261213);
  std::uniform_int_distribution<int> delay_ms(0, 1200);
  int kills_during_training = 0;
  for (int round = 0; round < kills; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    ASSERT_EQ(store.integrity_check(), "ok");
    // What was acknowledged before the last kill is all in the store, one by one.
    const Result<StoredPerson> stored = ReadStoredPerson(store.location);
    ASSERT_TRUE(stored.ok()) << stored.status().ToString();
    ASSERT_TRUE(HoldsAcknowledged(*stored, acked_ids, acked_versions));
    ServerProcess server(store.location, flags);
    ASSERT_TRUE(server.ok()) << server.log();
    auto models = v1::Models::NewStub(server.Channel());

    // ... and served: the newest acknowledged version, or a newer one whose training was
    // cut off after it committed.
    Result<v1::ClassInfo> info = GetPerson(models.get());
    ASSERT_TRUE(info.ok()) << info.status().ToString();
    EXPECT_GE(info->active_version(), *acked_versions.rbegin());
    EXPECT_EQ(info->num_examples(), static_cast<int>(stored->example_ids.size()));
    // The probe scan's person is found, by the active version alone.
    EXPECT_EQ(ProbedVersions(server), std::set<int64_t>{info->active_version()});

    // Upload and train until the kill; only answers that arrived count as acknowledged.
    std::mutex mu;
    std::vector<int64_t> ids_now;
    std::vector<int64_t> versions_now;
    std::atomic<bool> training{false};
    std::atomic<bool> stop{false};
    std::thread client([&, round] {
      for (int step = 0; !stop; ++step) {
        if (step % 2 == 0) {
          std::vector<int64_t> ids;
          if (AddExample(models.get(), examples[(round + step) % examples.size()], &ids)) {
            std::lock_guard<std::mutex> lock(mu);
            ids_now.insert(ids_now.end(), ids.begin(), ids.end());
          }
        } else {
          training = true;
          const int64_t v = TrainClass(models.get()).version;
          training = false;
          if (v > 0) {
            std::lock_guard<std::mutex> lock(mu);
            versions_now.push_back(v);
          }
        }
      }
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(rng)));
    kills_during_training += training.load();
    server.Kill();
    stop = true;
    client.join();
    acked_ids.insert(acked_ids.end(), ids_now.begin(), ids_now.end());
    acked_versions.insert(versions_now.begin(), versions_now.end());
  }
  EXPECT_EQ(store.integrity_check(), "ok");
  const Result<StoredPerson> stored = ReadStoredPerson(store.location);
  ASSERT_TRUE(stored.ok()) << stored.status().ToString();
  EXPECT_TRUE(HoldsAcknowledged(*stored, acked_ids, acked_versions));
  // How many kills hit a training is reported, not asserted: it depends on timing.
  std::printf("%d kills, %d during a training; %zu examples and %zu versions acknowledged\n", kills,
              kills_during_training, acked_ids.size(), acked_versions.size());
}

// The model version of each class in one answer.
using ModelVersions = std::map<std::string, int64_t>;

// Whether the model set `a` is `b` or came before it: no class is newer in `a`.
bool NoNewer(const ModelVersions& a, const ModelVersions& b) {
  for (const auto& [name, version] : a) {
    const auto it = b.find(name);
    if (it == b.end() || version > it->second) return false;
  }
  return true;
}

// `n` clients that recognise `request` on `server` until stopped, each answer's model
// versions recorded in arrival order; a failed call, or an answer without a detection of
// each of `classes` or with detections of two versions of one class, is a failure.
class RecognisingClients {
 public:
  RecognisingClients(const ServerProcess& server, const v1::RecognizeScanRequest& request,
                     const std::vector<std::string>& classes, int n) {
    for (int c = 0; c < n; ++c) {
      threads_.emplace_back([this, &server, request, classes] {
        auto recognition = v1::Recognition::NewStub(server.Channel());
        while (!stop_) {
          grpc::ClientContext ctx;
          ctx.set_deadline(In(60));
          v1::RecognizeScanResponse resp;
          const int epoch = epoch_;  // read before the request is sent
          const grpc::Status s = recognition->RecognizeScan(&ctx, request, &resp);
          std::map<std::string, std::set<int64_t>> in_answer;
          for (const auto& d : resp.detections()) {
            in_answer[d.class_name()].insert(d.model_version());
          }
          std::string wrong = s.ok() ? "" : s.error_message();
          ModelVersions versions;
          for (const std::string& name : classes) {
            const std::set<int64_t>& of_class = in_answer[name];
            if (of_class.size() == 1) {
              versions[name] = *of_class.begin();
            } else if (wrong.empty()) {
              wrong = std::to_string(of_class.size()) + " versions of " + name + " in one answer";
            }
          }
          std::lock_guard<std::mutex> lock(mu_);
          if (!wrong.empty()) {
            failures_.push_back(wrong);
          } else {
            versions_.push_back(versions);
            epochs_.push_back(epoch);
          }
        }
      });
    }
  }
  ~RecognisingClients() { Stop(); }

  void Stop() {
    stop_ = true;
    for (std::thread& t : threads_) {
      if (t.joinable()) t.join();
    }
  }
  // Starts a new epoch (call it after a change to what is served has returned): every
  // request sent from now on belongs to it, and so must see the change.
  int NextEpoch() { return ++epoch_; }
  // Waits until `n` answers to requests sent in epoch `epoch` or later came (bounded
  // generously: under the sanitizers one recognition takes seconds), and gives their
  // versions. Requests sent before, still in flight, do not count.
  std::set<ModelVersions> VersionsSince(int epoch, size_t n) const {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(300);
    while (std::chrono::steady_clock::now() < give_up) {
      {
        std::lock_guard<std::mutex> lock(mu_);
        if (static_cast<size_t>(std::count_if(epochs_.begin(), epochs_.end(),
                                              [&](int e) { return e >= epoch; })) >= n) {
          break;
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    std::lock_guard<std::mutex> lock(mu_);
    std::set<ModelVersions> seen;
    for (size_t i = 0; i < versions_.size(); ++i) {
      if (epochs_[i] >= epoch) seen.insert(versions_[i]);
    }
    return seen;
  }
  // How many answers came from each model set.
  std::map<ModelVersions, int> AnswersByVersions() const {
    std::lock_guard<std::mutex> lock(mu_);
    std::map<ModelVersions, int> out;
    for (const ModelVersions& v : versions_) ++out[v];
    return out;
  }
  std::vector<std::string> failures() const {
    std::lock_guard<std::mutex> lock(mu_);
    return failures_;
  }

 private:
  mutable std::mutex mu_;
  std::vector<std::string> failures_;    // GUARDED_BY(mu_)
  std::vector<ModelVersions> versions_;  // GUARDED_BY(mu_)
  std::vector<int> epochs_;              // GUARDED_BY(mu_); each answer's request's epoch
  std::atomic<int> epoch_{0};
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

TEST(FaultToleranceE2eTest, SigkillDuringUploadAndTrainingLosesNothingAcknowledged) {
  TempDir dir("silhouette_crash");
  const std::string file = dir.File("store.db");
  KillWhileUploadingAndTraining({file, [&] { return IntegrityCheck(file); }}, /*kills=*/50);
}

TEST(FaultToleranceE2eTest, SigkillDuringUploadAndTrainingOnPostgresLosesNothingAcknowledged) {
  Result<std::unique_ptr<PostgresServer>> pg = PostgresServer::Start();
  ASSERT_TRUE(pg.ok()) << pg.status().ToString();
  Result<std::string> uri = (*pg)->CreateDatabase("crash");
  ASSERT_TRUE(uri.ok()) << uri.status().ToString();
  // 20 kills, not 50: a round takes longer on PostgreSQL, and 20 still land in uploads
  // and in trainings (the figures printed).
  KillWhileUploadingAndTraining({*uri}, /*kills=*/20);
}

TEST(FaultToleranceE2eTest, PostgresCrashDuringATrainingFailsItAndServingResumesWhenBack) {
  Result<std::unique_ptr<PostgresServer>> pg = PostgresServer::Start();
  ASSERT_TRUE(pg.ok()) << pg.status().ToString();
  Result<std::string> uri = (*pg)->CreateDatabase("crash_during_training");
  ASSERT_TRUE(uri.ok()) << uri.status().ToString();
  const std::vector<v1::AddExamplesRequest> examples = PersonExamples(9, /*seed=*/5);
  ASSERT_EQ(examples.size(), 9u);
  ServerProcess server(*uri, {"--no-seed-class"});
  ASSERT_TRUE(server.ok()) << server.log();
  auto models = v1::Models::NewStub(server.Channel());
  ASSERT_TRUE(CreateClass(models.get()));
  std::vector<int64_t> acked_ids;
  for (int i = 0; i < 8; ++i) ASSERT_TRUE(AddExample(models.get(), examples[i], &acked_ids));
  const int64_t first = TrainClass(models.get()).version;
  ASSERT_GT(first, 0);
  ASSERT_TRUE(AddExample(models.get(), examples[8], &acked_ids));

  // The next training's save waits, inside its transaction, for the row that orders the
  // store's writes, held here; once the store's session is seen waiting for it, the
  // crash cuts the transaction off before its commit, whatever the timing.
  testing::RawPg holder(*uri);
  holder.Exec("BEGIN");
  holder.Exec("SELECT value FROM store_generation FOR UPDATE");
  std::future<Trained> training =
      std::async(std::launch::async, [&] { return TrainClass(models.get()); });
  testing::RawPg observer(*uri);
  bool save_waiting = false;
  for (int tries = 0; tries < 15000 && !save_waiting; ++tries) {
    save_waiting = observer.Int(
                       "SELECT count(*) FROM pg_stat_activity WHERE wait_event_type = 'Lock' "
                       "AND application_name = 'silhouette'") > 0;
    if (!save_waiting) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(save_waiting) << "the training's save never waited for the generation row";
  (*pg)->Crash();
  const Trained cut = training.get();
  EXPECT_EQ(cut.status.error_code(), grpc::StatusCode::UNAVAILABLE) << cut.status.error_message();
  std::printf("the training cut off by the crash: %s\n", cut.status.error_message().c_str());

  // Alive, but not ready while the database is down.
  EXPECT_GE(SecondsUntilHealth(server, HealthCheckResponse::NOT_SERVING), 0) << server.log();
  EXPECT_EQ(HealthOf(server, "liveness"), HealthCheckResponse::SERVING);

  // PostgreSQL recovers from its WAL on the same data; the server serves again.
  ASSERT_TRUE((*pg)->Restart().ok());
  ASSERT_GE(SecondsUntilHealth(server, HealthCheckResponse::SERVING), 0) << server.log();
  const Result<StoredPerson> stored = ReadStoredPerson(*uri);
  ASSERT_TRUE(stored.ok()) << stored.status().ToString();
  EXPECT_TRUE(HoldsAcknowledged(*stored, acked_ids, {first}));
  // One consistent version: the cut-off training left nothing, the first one serves.
  EXPECT_EQ(stored->versions, std::set<int64_t>{first});
  const Result<v1::ClassInfo> info = GetPerson(models.get());
  ASSERT_TRUE(info.ok()) << info.status().ToString();
  EXPECT_EQ(info->active_version(), first);
  EXPECT_EQ(info->num_examples(), static_cast<int>(acked_ids.size()));
  EXPECT_EQ(ProbedVersions(server), std::set<int64_t>{first});
  // And it trains again, and serves what it trained.
  const Trained again = TrainClass(models.get());
  ASSERT_TRUE(again.status.ok()) << again.status.error_message();
  EXPECT_GT(again.version, first);
  EXPECT_EQ(ProbedVersions(server), std::set<int64_t>{again.version});
}

TEST(FaultToleranceE2eTest, RecognitionKeepsSucceedingWhileTwoClassesAreRetrainedAtOnce) {
  TempDir dir("silhouette_retrain");
  const std::vector<v1::AddExamplesRequest> persons = PersonExamples(9, /*seed=*/5);
  const std::vector<v1::AddExamplesRequest> obstacles = ObstacleExamples(9, /*seed=*/5);
  ASSERT_EQ(persons.size(), 9u);
  ASSERT_EQ(obstacles.size(), 9u);
  ServerProcess server(dir.File("store.db"), {"--no-seed-class"});
  ASSERT_TRUE(server.ok()) << server.log();
  auto models = v1::Models::NewStub(server.Channel());
  ASSERT_TRUE(CreateClass(models.get(), kPerson));
  ASSERT_TRUE(CreateClass(models.get(), kObstacle));
  for (int i = 0; i < 8; ++i) {
    ASSERT_TRUE(AddExample(models.get(), persons[i]));
    ASSERT_TRUE(AddExample(models.get(), obstacles[i]));
  }
  const int64_t person_first = TrainClass(models.get(), kPerson).version;
  const int64_t obstacle_first = TrainClass(models.get(), kObstacle).version;
  ASSERT_GT(person_first, 0);
  ASSERT_GT(obstacle_first, 0);
  const ModelVersions old_set = {{kPerson, person_first}, {kObstacle, obstacle_first}};

  // Every answer has a detection of each class, whose version tells which model answered.
  RecognisingClients clients(server, ProbeRequest(), {kPerson, kObstacle}, 3);
  // Answers that came before the retrainings began: the old set.
  EXPECT_EQ(clients.VersionsSince(0, 6), std::set<ModelVersions>{old_set});

  // Both retrained at once, each with one more example, while the clients run.
  ASSERT_TRUE(AddExample(models.get(), persons[8]));
  ASSERT_TRUE(AddExample(models.get(), obstacles[8]));
  std::future<Trained> person =
      std::async(std::launch::async, [&] { return TrainClass(models.get(), kPerson); });
  std::future<Trained> obstacle =
      std::async(std::launch::async, [&] { return TrainClass(models.get(), kObstacle); });
  const Trained person_second = person.get();
  const Trained obstacle_second = obstacle.get();
  ASSERT_TRUE(person_second.status.ok()) << person_second.status.error_message();
  ASSERT_TRUE(obstacle_second.status.ok()) << obstacle_second.status.error_message();
  EXPECT_GT(person_second.version, person_first);
  EXPECT_GT(obstacle_second.version, obstacle_first);
  const ModelVersions new_set = {{kPerson, person_second.version},
                                 {kObstacle, obstacle_second.version}};
  // Requests sent after both trainings were acknowledged: the new set.
  const std::set<ModelVersions> after = clients.VersionsSince(clients.NextEpoch(), 6);
  clients.Stop();

  const std::vector<std::string> failures = clients.failures();
  EXPECT_TRUE(failures.empty()) << failures.size() << " failures, first: " << failures.front();
  EXPECT_EQ(after, std::set<ModelVersions>{new_set});
  // Every answer is a set the server held on its way from the old set to the new one,
  // one class swapped at a time: between the two, and in one order for all answers.
  const std::map<ModelVersions, int> answers = clients.AnswersByVersions();
  for (const auto& [set, count] : answers) {
    EXPECT_TRUE(NoNewer(old_set, set) && NoNewer(set, new_set))
        << "an answer from a model set never trained: person " << set.at(kPerson) << ", obstacle "
        << set.at(kObstacle);
    for (const auto& [other, other_count] : answers) {
      EXPECT_TRUE(NoNewer(set, other) || NoNewer(other, set))
          << "answers disagree on which class was swapped in first";
    }
    std::printf("%d answers from person version %lld with obstacle version %lld\n", count,
                static_cast<long long>(set.at(kPerson)), static_cast<long long>(set.at(kObstacle)));
  }
}

TEST(FaultToleranceE2eTest, RollbackWhileServingFailsNoCallAndEachAnswerIsOneVersion) {
  TempDir dir("silhouette_rollback");
  const std::vector<v1::AddExamplesRequest> examples = PersonExamples(9, /*seed=*/5);
  ASSERT_EQ(examples.size(), 9u);
  ServerProcess server(dir.File("store.db"), {"--no-seed-class"});
  ASSERT_TRUE(server.ok()) << server.log();
  auto models = v1::Models::NewStub(server.Channel());
  ASSERT_TRUE(CreateClass(models.get()));
  for (int i = 0; i < 8; ++i) ASSERT_TRUE(AddExample(models.get(), examples[i]));
  const int64_t first = TrainClass(models.get()).version;
  ASSERT_TRUE(AddExample(models.get(), examples[8]));
  const int64_t second = TrainClass(models.get()).version;
  ASSERT_EQ(first, 1);
  ASSERT_EQ(second, 2);

  // The CLI lists both, the newest active.
  const std::string cli = "--server " + server.address() + " ";
  const testing::BinaryRun listed =
      testing::RunBuiltBinary("silhouette", cli + "class versions person");
  ASSERT_EQ(listed.exit_code, 0) << listed.out;
  auto line_of = [&](const std::string& start) {
    const size_t at = listed.out.find(start);
    if (at == std::string::npos) return std::string();
    return listed.out.substr(at, listed.out.find('\n', at) - at);
  };
  EXPECT_NE(line_of("version 1 "), "") << listed.out;
  EXPECT_EQ(line_of("version 1 ").find(" active "), std::string::npos) << listed.out;
  EXPECT_NE(line_of("version 2 ").find(" active "), std::string::npos) << listed.out;

  RecognisingClients clients(server, ProbeRequest(), {kPerson}, 4);
  const auto person_at = [](int64_t v) { return std::set<ModelVersions>{{{kPerson, v}}}; };
  EXPECT_EQ(clients.VersionsSince(0, 8), person_at(2));

  // Roll back to version 1 through the CLI, then forward to 2 through the API.
  const testing::BinaryRun back =
      testing::RunBuiltBinary("silhouette", cli + "class activate person 1");
  ASSERT_EQ(back.exit_code, 0) << back.out;
  EXPECT_NE(back.out.find("now serves version 1"), std::string::npos) << back.out;
  const std::set<ModelVersions> rolled_back = clients.VersionsSince(clients.NextEpoch(), 12);
  {
    grpc::ClientContext ctx;
    v1::ActivateVersionRequest req;
    req.set_name(kPerson);
    req.set_version(2);
    v1::ClassInfo info;
    const grpc::Status s = models->ActivateVersion(&ctx, req, &info);
    ASSERT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(info.active_version(), 2);
  }
  const std::set<ModelVersions> forward = clients.VersionsSince(clients.NextEpoch(), 12);
  clients.Stop();

  const std::vector<std::string> failures = clients.failures();
  EXPECT_TRUE(failures.empty()) << failures.size() << " failures, first: " << failures.front();
  EXPECT_EQ(rolled_back, person_at(1));
  EXPECT_EQ(forward, person_at(2));
  // A version that is not stored is NOT_FOUND and changes nothing.
  grpc::ClientContext ctx;
  v1::ActivateVersionRequest missing;
  missing.set_name(kPerson);
  missing.set_version(9);
  v1::ClassInfo info;
  EXPECT_EQ(models->ActivateVersion(&ctx, missing, &info).error_code(),
            grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(GetPerson(models.get())->active_version(), 2);
}

}  // namespace
}  // namespace silhouette
