// Fault tolerance of the real server binary:
//  - crash safety: the server is killed with SIGKILL at random moments while a client
//    uploads examples and trains, 50 times; after each kill the store file passes
//    PRAGMA integrity_check, the restarted server serves a model at least as new as
//    the last one a training acknowledged, and no acknowledged example is lost;
//  - retraining while serving: concurrent clients recognise while the class is retrained
//    and swapped in twice; no request fails and every answer comes from one model
//    version that existed, never a mix;
//  - rolling back while serving: four clients recognise while ActivateVersion switches
//    the class to its first version and back (through the CLI); no request fails, every
//    answer comes from one version, and each activated version answers.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "proto/convert.h"
#include "silhouette/synth/demo_scenes.h"
#include "silhouette/v1/silhouette.grpc.pb.h"
#include "tests/e2e/server_process.h"
#include "tests/testing/built_binary.h"

namespace silhouette {
namespace {

namespace fs = std::filesystem;
using testing::ServerProcess;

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
    req.set_class_name("person");
    v1::ScanExample* ex = req.add_examples()->mutable_scan();
    ScanToProto(scan.scan, ex->mutable_scan());
    for (int k = 0; k < scan.scan.size(); ++k) {
      if (scan.marked[k]) ex->mutable_indices()->add_indices(k);
    }
    out.push_back(std::move(req));
  }
  return out;
}

std::chrono::system_clock::time_point In(int seconds) {
  return std::chrono::system_clock::now() + std::chrono::seconds(seconds);
}

// Trains with one fast descriptor; returns the new version, or 0 when the call failed.
int64_t Train(v1::Models::Stub* models) {
  grpc::ClientContext ctx;
  ctx.set_deadline(In(120));
  v1::TrainClassRequest req;
  req.set_class_name("person");
  req.add_descriptors("geometric_hu");
  auto reader = models->TrainClass(&ctx, req);
  v1::TrainProgress progress;
  int64_t version = 0;
  while (reader->Read(&progress)) {
    if (progress.has_result()) version = progress.result().model_version();
  }
  return reader->Finish().ok() ? version : 0;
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

bool CreatePerson(v1::Models::Stub* models) {
  grpc::ClientContext ctx;
  ctx.set_deadline(In(30));
  v1::CreateClassRequest create;
  create.set_name("person");
  v1::ClassInfo info;
  return models->CreateClass(&ctx, create, &info).ok();
}

Result<v1::ClassInfo> GetPerson(v1::Models::Stub* models) {
  grpc::ClientContext ctx;
  ctx.set_deadline(In(30));
  v1::GetClassRequest req;
  req.set_name("person");
  v1::ClassInfo info;
  const grpc::Status s = models->GetClass(&ctx, req, &info);
  if (!s.ok()) return Status::Internal(s.error_message());
  return info;
}

// The integers `sql` selects from a store file no process has open (empty when it cannot
// be read).
std::set<int64_t> QueryIds(const std::string& path, const char* sql) {
  std::set<int64_t> out;
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* st = nullptr;
    sqlite3_prepare_v2(db, sql, -1, &st, nullptr);
    while (st != nullptr && sqlite3_step(st) == SQLITE_ROW) out.insert(sqlite3_column_int64(st, 0));
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  return out;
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

// `n` clients that recognise `request` on `server` until stopped, each answer's model
// version recorded in arrival order; a failed call, or an answer without a detection or
// with detections of two versions, is a failure.
class RecognisingClients {
 public:
  RecognisingClients(const ServerProcess& server, const v1::RecognizeScanRequest& request, int n) {
    for (int c = 0; c < n; ++c) {
      threads_.emplace_back([this, &server, request] {
        auto recognition = v1::Recognition::NewStub(server.Channel());
        while (!stop_) {
          grpc::ClientContext ctx;
          ctx.set_deadline(In(60));
          v1::RecognizeScanResponse resp;
          const int epoch = epoch_;  // read before the request is sent
          const grpc::Status s = recognition->RecognizeScan(&ctx, request, &resp);
          std::set<int64_t> in_answer;
          for (const auto& d : resp.detections()) in_answer.insert(d.model_version());
          std::lock_guard<std::mutex> lock(mu_);
          if (!s.ok()) {
            failures_.push_back(s.error_message());
          } else if (in_answer.size() != 1) {
            failures_.push_back(std::to_string(in_answer.size()) + " model versions in one answer");
          } else {
            versions_.push_back(*in_answer.begin());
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
  size_t answers() const {
    std::lock_guard<std::mutex> lock(mu_);
    return versions_.size();
  }
  // Starts a new epoch (call it after a change to what is served has returned): every
  // request sent from now on belongs to it, and so must see the change.
  int NextEpoch() { return ++epoch_; }
  // Waits until `n` answers to requests sent in epoch `epoch` or later came (bounded
  // generously: under the sanitizers one recognition takes seconds), and gives their
  // versions. Requests sent before, still in flight, do not count.
  std::set<int64_t> VersionsSince(int epoch, size_t n) const {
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
    std::set<int64_t> seen;
    for (size_t i = 0; i < versions_.size(); ++i) {
      if (epochs_[i] >= epoch) seen.insert(versions_[i]);
    }
    return seen;
  }
  // Waits (bounded as above) until an answer came from `version`.
  bool WaitForVersion(int64_t version) const {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(300);
    while (std::chrono::steady_clock::now() < give_up) {
      {
        std::lock_guard<std::mutex> lock(mu_);
        if (std::find(versions_.begin(), versions_.end(), version) != versions_.end()) return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }
  std::set<int64_t> AllVersions() const {
    std::lock_guard<std::mutex> lock(mu_);
    return std::set<int64_t>(versions_.begin(), versions_.end());
  }
  std::vector<std::string> failures() const {
    std::lock_guard<std::mutex> lock(mu_);
    return failures_;
  }

 private:
  mutable std::mutex mu_;
  std::vector<std::string> failures_;  // GUARDED_BY(mu_)
  std::vector<int64_t> versions_;      // GUARDED_BY(mu_)
  std::vector<int> epochs_;            // GUARDED_BY(mu_); each answer's request's epoch
  std::atomic<int> epoch_{0};
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

TEST(FaultToleranceE2eTest, SigkillDuringUploadAndTrainingLosesNothingAcknowledged) {
  TempDir dir("silhouette_crash");
  const std::string store = dir.File("store.db");
  const std::vector<v1::AddExamplesRequest> examples = PersonExamples(14, /*seed=*/5);
  ASSERT_EQ(examples.size(), 14u);
  // Every version is kept, so each acknowledged one can be looked for.
  const std::vector<std::string> flags = {"--no-seed-class", "--keep-versions", "1000000"};

  // Acknowledged so far: the ids of the examples the server stored (it answered OK), and
  // the versions trainings answered with. Each must be in the store after every kill.
  std::vector<int64_t> acked_ids;
  std::set<int64_t> acked_versions;
  {
    ServerProcess server(store, flags);
    ASSERT_TRUE(server.ok()) << server.log();
    auto models = v1::Models::NewStub(server.Channel());
    ASSERT_TRUE(CreatePerson(models.get()));
    for (int i = 0; i < 8; ++i) ASSERT_TRUE(AddExample(models.get(), examples[i], &acked_ids));
    const int64_t first = Train(models.get());
    ASSERT_GT(first, 0);
    acked_versions.insert(first);
    server.Kill();
  }

  std::mt19937 rng(20261213);
  std::uniform_int_distribution<int> delay_ms(0, 1200);
  // A scan in which the person model finds the person, so the version answering is seen.
  const Result<std::vector<DemoTrainingScan>> probe = MakeDemoTrainingScans(1, /*seed=*/5);
  ASSERT_TRUE(probe.ok());
  v1::RecognizeScanRequest recognize;
  ScanToProto((*probe)[0].scan, recognize.mutable_scan());
  int kills_during_training = 0;
  constexpr int kKills = 50;
  for (int round = 0; round < kKills; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    ASSERT_EQ(IntegrityCheck(store), "ok");
    // What was acknowledged before the last kill is all in the file, one by one.
    const std::set<int64_t> stored_ids = QueryIds(store, "SELECT id FROM examples");
    for (int64_t id : acked_ids) {
      ASSERT_EQ(stored_ids.count(id), 1u) << "acknowledged example " << id << " lost";
    }
    const std::set<int64_t> stored_versions =
        QueryIds(store, "SELECT DISTINCT version FROM models");
    for (int64_t v : acked_versions) {
      ASSERT_EQ(stored_versions.count(v), 1u) << "acknowledged version " << v << " lost";
    }
    ServerProcess server(store, flags);
    ASSERT_TRUE(server.ok()) << server.log();
    auto models = v1::Models::NewStub(server.Channel());
    auto recognition = v1::Recognition::NewStub(server.Channel());

    // ... and served: the newest acknowledged version, or a newer one whose training was
    // cut off after it committed.
    Result<v1::ClassInfo> info = GetPerson(models.get());
    ASSERT_TRUE(info.ok()) << info.status().ToString();
    EXPECT_GE(info->active_version(), *acked_versions.rbegin());
    EXPECT_EQ(info->num_examples(), static_cast<int>(stored_ids.size()));
    {
      grpc::ClientContext ctx;
      ctx.set_deadline(In(60));
      v1::RecognizeScanResponse resp;
      ASSERT_TRUE(recognition->RecognizeScan(&ctx, recognize, &resp).ok());
      ASSERT_GT(resp.detections_size(), 0) << "the probe scan's person was not found";
      for (const auto& d : resp.detections()) EXPECT_EQ(d.model_version(), info->active_version());
    }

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
          const int64_t v = Train(models.get());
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
  EXPECT_EQ(IntegrityCheck(store), "ok");
  const std::set<int64_t> stored_ids = QueryIds(store, "SELECT id FROM examples");
  for (int64_t id : acked_ids) EXPECT_EQ(stored_ids.count(id), 1u) << "example " << id << " lost";
  // How many kills hit a training is reported, not asserted: it depends on timing.
  std::printf("%d kills, %d during a training; %zu examples and %zu versions acknowledged\n",
              kKills, kills_during_training, acked_ids.size(), acked_versions.size());
}

TEST(FaultToleranceE2eTest, RecognitionKeepsSucceedingWhileTheClassIsRetrained) {
  TempDir dir("silhouette_retrain");
  const std::vector<v1::AddExamplesRequest> examples = PersonExamples(12, /*seed=*/5);
  ASSERT_FALSE(examples.empty());
  ServerProcess server(dir.File("store.db"), {"--no-seed-class"});
  ASSERT_TRUE(server.ok()) << server.log();
  auto models = v1::Models::NewStub(server.Channel());
  ASSERT_TRUE(CreatePerson(models.get()));
  for (int i = 0; i < 8; ++i) AddExample(models.get(), examples[i]);
  const int64_t first = Train(models.get());
  ASSERT_GT(first, 0);

  // A scan in which the person model finds the person: every answer has a detection
  // whose version tells which model answered.
  const Result<std::vector<DemoTrainingScan>> probe = MakeDemoTrainingScans(1, /*seed=*/5);
  ASSERT_TRUE(probe.ok());
  v1::RecognizeScanRequest recognize;
  ScanToProto((*probe)[0].scan, recognize.mutable_scan());

  RecognisingClients clients(server, recognize, 3);
  // Two retrainings, each with one more example, swapped in while the clients run; after
  // each, the clients go on until an answer came from the new model.
  std::vector<int64_t> versions = {first};
  for (int i = 0; i < 2; ++i) {
    AddExample(models.get(), examples[8 + i]);
    const int64_t v = Train(models.get());
    EXPECT_GT(v, versions.back());
    versions.push_back(v);
    EXPECT_TRUE(clients.WaitForVersion(v)) << "version " << v << " never answered";
  }
  clients.Stop();
  const std::vector<std::string> failures = clients.failures();
  const std::set<int64_t> versions_seen = clients.AllVersions();

  EXPECT_TRUE(failures.empty()) << failures.size() << " failures, first: " << failures.front();
  EXPECT_GT(clients.answers(), 2u);
  for (int64_t v : versions_seen) {
    EXPECT_TRUE(std::find(versions.begin(), versions.end(), v) != versions.end())
        << "version " << v << " was never trained";
  }
  // Each swapped-in model answered too, not only the first.
  for (int64_t v : versions)
    EXPECT_EQ(versions_seen.count(v), 1u) << "version " << v << " never answered";
}

TEST(FaultToleranceE2eTest, RollbackWhileServingFailsNoCallAndEachAnswerIsOneVersion) {
  TempDir dir("silhouette_rollback");
  const std::vector<v1::AddExamplesRequest> examples = PersonExamples(9, /*seed=*/5);
  ASSERT_EQ(examples.size(), 9u);
  ServerProcess server(dir.File("store.db"), {"--no-seed-class"});
  ASSERT_TRUE(server.ok()) << server.log();
  auto models = v1::Models::NewStub(server.Channel());
  ASSERT_TRUE(CreatePerson(models.get()));
  for (int i = 0; i < 8; ++i) ASSERT_TRUE(AddExample(models.get(), examples[i]));
  const int64_t first = Train(models.get());
  ASSERT_TRUE(AddExample(models.get(), examples[8]));
  const int64_t second = Train(models.get());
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

  const Result<std::vector<DemoTrainingScan>> probe = MakeDemoTrainingScans(1, /*seed=*/5);
  ASSERT_TRUE(probe.ok());
  v1::RecognizeScanRequest recognize;
  ScanToProto((*probe)[0].scan, recognize.mutable_scan());

  RecognisingClients clients(server, recognize, 4);
  const std::set<int64_t> before = clients.VersionsSince(0, 8);
  EXPECT_EQ(before, (std::set<int64_t>{2}));

  // Roll back to version 1 through the CLI, then forward to 2 through the API.
  const testing::BinaryRun back =
      testing::RunBuiltBinary("silhouette", cli + "class activate person 1");
  ASSERT_EQ(back.exit_code, 0) << back.out;
  EXPECT_NE(back.out.find("now serves version 1"), std::string::npos) << back.out;
  const std::set<int64_t> rolled_back = clients.VersionsSince(clients.NextEpoch(), 12);
  {
    grpc::ClientContext ctx;
    v1::ActivateVersionRequest req;
    req.set_name("person");
    req.set_version(2);
    v1::ClassInfo info;
    const grpc::Status s = models->ActivateVersion(&ctx, req, &info);
    ASSERT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(info.active_version(), 2);
  }
  const std::set<int64_t> forward = clients.VersionsSince(clients.NextEpoch(), 12);
  clients.Stop();

  const std::vector<std::string> failures = clients.failures();
  EXPECT_TRUE(failures.empty()) << failures.size() << " failures, first: " << failures.front();
  EXPECT_EQ(rolled_back, (std::set<int64_t>{1}));
  EXPECT_EQ(forward, (std::set<int64_t>{2}));
  // A version that is not stored is NOT_FOUND and changes nothing.
  grpc::ClientContext ctx;
  v1::ActivateVersionRequest missing;
  missing.set_name("person");
  missing.set_version(9);
  v1::ClassInfo info;
  EXPECT_EQ(models->ActivateVersion(&ctx, missing, &info).error_code(),
            grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(GetPerson(models.get())->active_version(), 2);
}

}  // namespace
}  // namespace silhouette
