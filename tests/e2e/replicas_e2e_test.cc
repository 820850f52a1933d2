// Scale-out on PostgreSQL: a real PostgreSQL server in a temporary directory
// on a loopback port and three silhouette-server processes sharing its database. A
// class trained through one replica is served by the other two (they poll the store's
// change generation); a retrain through another replica swaps in everywhere; two
// replicas never train one class at once (the store's lease); a deletion reaches all.
// The time from a training's answer to the last replica serving it is printed; the
// figure is measured in docs/BENCHMARKS.md, not asserted here.
#include <gtest/gtest.h>
#include <libpq-fe.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <future>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "grpc/health/v1/health.grpc.pb.h"
#include "proto/convert.h"
#include "silhouette/synth/demo_scenes.h"
#include "silhouette/v1/silhouette.grpc.pb.h"
#include "tests/e2e/server_process.h"
#include "tests/testing/postgres_server.h"

namespace silhouette {
namespace {

using testing::HealthOf;
using testing::PostgresServer;
using testing::SecondsUntilHealth;
using testing::ServerProcess;

std::chrono::system_clock::time_point In(int seconds) {
  return std::chrono::system_clock::now() + std::chrono::seconds(seconds);
}

struct Replica {
  std::unique_ptr<ServerProcess> process;
  std::unique_ptr<v1::Models::Stub> models;
  std::unique_ptr<v1::Recognition::Stub> recognition;
};

// Trains "person" through `models`; the status, and the version on success.
grpc::Status Train(v1::Models::Stub* models, int64_t* version) {
  grpc::ClientContext ctx;
  ctx.set_deadline(In(300));
  v1::TrainClassRequest req;
  req.set_class_name("person");
  auto reader = models->TrainClass(&ctx, req);
  v1::TrainProgress progress;
  while (reader->Read(&progress)) {
    if (progress.has_result()) *version = progress.result().model_version();
  }
  return reader->Finish();
}

// The version of "person" that `replica` recognises with: 0 while it serves none (the
// server answers FAILED_PRECONDITION), -1 on another error or no detection.
int64_t ServedVersion(const Replica& replica, const v1::RecognizeScanRequest& probe) {
  grpc::ClientContext ctx;
  ctx.set_deadline(In(60));
  v1::RecognizeScanResponse resp;
  const grpc::Status s = replica.recognition->RecognizeScan(&ctx, probe, &resp);
  if (s.error_code() == grpc::StatusCode::FAILED_PRECONDITION) return 0;
  if (!s.ok() || resp.detections().empty()) return -1;
  return resp.detections(0).model_version();
}

// Waits until every replica but `except` serves `version`; the seconds it took, or a
// negative number after 60 s (far beyond the one second the issue asks for: a slow CI
// machine must not fail the test, the figure is measured apart).
double SecondsUntilServed(const std::vector<Replica>& replicas, size_t except, int64_t version,
                          const v1::RecognizeScanRequest& probe) {
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - start < std::chrono::seconds(60)) {
    bool all = true;
    for (size_t i = 0; i < replicas.size() && all; ++i) {
      if (i != except) all = ServedVersion(replicas[i], probe) == version;
    }
    if (all) {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return -1;
}

TEST(ReplicasE2eTest, ThreeReplicasOnOnePostgresServeWhatAnyOfThemTrains) {
  Result<std::unique_ptr<PostgresServer>> pg = PostgresServer::Start();
  ASSERT_TRUE(pg.ok()) << pg.status().ToString();
  Result<std::string> uri = (*pg)->CreateDatabase("replicas");
  ASSERT_TRUE(uri.ok()) << uri.status().ToString();

  // Started at once: the three race to migrate the empty database.
  std::vector<std::future<std::unique_ptr<ServerProcess>>> starting;
  for (int i = 0; i < 3; ++i) {
    starting.push_back(std::async(std::launch::async, [&, i] {
      return std::make_unique<ServerProcess>(
          *uri, std::vector<std::string>{"--no-seed-class", "--replica-id",
                                         "replica-" + std::to_string(i)});
    }));
  }
  std::vector<Replica> replicas;
  for (auto& f : starting) {
    Replica r;
    r.process = f.get();
    ASSERT_TRUE(r.process->ok()) << r.process->log();
    r.models = v1::Models::NewStub(r.process->Channel());
    r.recognition = v1::Recognition::NewStub(r.process->Channel());
    replicas.push_back(std::move(r));
  }
  // The serving log names the store without its password (none here) and the replica.
  EXPECT_NE(replicas[1].process->log().find("\"replica_id\":\"replica-1\""), std::string::npos);

  // Through replica 0: the class and its examples.
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(In(30));
    v1::CreateClassRequest create;
    create.set_name("person");
    v1::ClassInfo info;
    ASSERT_TRUE(replicas[0].models->CreateClass(&ctx, create, &info).ok());
  }
  Result<std::vector<DemoTrainingScan>> scans = MakeDemoTrainingScans(12, /*seed=*/5);
  ASSERT_TRUE(scans.ok());
  int added = 0;
  for (const DemoTrainingScan& scan : *scans) {
    v1::AddExamplesRequest req;
    req.set_class_name("person");
    v1::ScanExample* ex = req.add_examples()->mutable_scan();
    ScanToProto(scan.scan, ex->mutable_scan());
    for (int k = 0; k < scan.scan.size(); ++k) {
      if (scan.marked[k]) ex->mutable_indices()->add_indices(k);
    }
    grpc::ClientContext ctx;
    ctx.set_deadline(In(60));
    v1::AddExamplesResponse resp;
    added += replicas[0].models->AddExamples(&ctx, req, &resp).ok();
  }
  ASSERT_GE(added, 8);
  // Every replica sees the class in the shared store.
  for (const Replica& r : replicas) {
    grpc::ClientContext ctx;
    ctx.set_deadline(In(30));
    v1::GetClassRequest get;
    get.set_name("person");
    v1::ClassInfo info;
    ASSERT_TRUE(r.models->GetClass(&ctx, get, &info).ok());
    EXPECT_EQ(info.num_examples(), added);
  }

  v1::RecognizeScanRequest probe;
  ScanToProto((*scans)[0].scan, probe.mutable_scan());
  probe.mutable_options()->add_classes("person");
  EXPECT_EQ(ServedVersion(replicas[1], probe), 0);  // nothing trained yet

  // Trained through replica 0, served by 1 and 2.
  int64_t v1_version = 0;
  ASSERT_TRUE(Train(replicas[0].models.get(), &v1_version).ok());
  const double first = SecondsUntilServed(replicas, 0, v1_version, probe);
  EXPECT_GE(first, 0) << "replicas 1 and 2 never served version " << v1_version;

  // Retrained through replica 1, served by 0 and 2.
  int64_t v2_version = 0;
  ASSERT_TRUE(Train(replicas[1].models.get(), &v2_version).ok());
  EXPECT_GT(v2_version, v1_version);
  const double second = SecondsUntilServed(replicas, 1, v2_version, probe);
  EXPECT_GE(second, 0) << "replicas 0 and 2 never served version " << v2_version;
  std::printf(
      "served by the other replicas %.3f s and %.3f s after the training answered "
      "(--store-poll-ms at its default)\n",
      first, second);

  // While another replica holds the class's training lease (a row of the store, as a
  // replica training now leaves it), a training through any replica is refused naming
  // the holder; once the lease is gone, it trains. (Held through SQL, not by racing two
  // trainings: which of two would start first is up to the scheduler.)
  auto sql = [&](const std::string& statement) {
    PGconn* conn = PQconnectdb(uri->c_str());
    ASSERT_EQ(PQstatus(conn), CONNECTION_OK) << PQerrorMessage(conn);
    PGresult* r = PQexec(conn, statement.c_str());
    EXPECT_EQ(PQresultStatus(r), PGRES_COMMAND_OK) << PQerrorMessage(conn);
    PQclear(r);
    PQfinish(conn);
  };
  sql("INSERT INTO training_leases (class_id, owner, expires_unix_ms) "
      "SELECT id, 'replica-elsewhere', (extract(epoch FROM clock_timestamp()) * 1000)::bigint "
      "+ 3600000 FROM classes WHERE name = 'person'");
  int64_t refused_version = 0;
  const grpc::Status refused = Train(replicas[2].models.get(), &refused_version);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << refused.error_message();
  EXPECT_NE(refused.error_message().find("replica-elsewhere"), std::string::npos)
      << refused.error_message();
  sql("DELETE FROM training_leases");
  int64_t v3_version = 0;
  ASSERT_TRUE(Train(replicas[2].models.get(), &v3_version).ok());
  EXPECT_GT(v3_version, v2_version);

  // Rolled back through replica 2 to the first version: it serves it at once, and the
  // others after their next poll.
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(In(30));
    v1::ActivateVersionRequest req;
    req.set_name("person");
    req.set_version(v1_version);
    v1::ClassInfo info;
    const grpc::Status s = replicas[2].models->ActivateVersion(&ctx, req, &info);
    ASSERT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(info.active_version(), v1_version);
  }
  EXPECT_EQ(ServedVersion(replicas[2], probe), v1_version);
  EXPECT_GE(SecondsUntilServed(replicas, 2, v1_version, probe), 0)
      << "replicas 0 and 1 never served the rolled-back version " << v1_version;

  // A PostgreSQL store is backed up with pg_dump: both calls say so, UNIMPLEMENTED.
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(In(30));
    auto reader = replicas[0].models->BackupStore(&ctx, v1::BackupStoreRequest());
    v1::StoreFileChunk chunk;
    EXPECT_FALSE(reader->Read(&chunk));
    const grpc::Status s = reader->Finish();
    EXPECT_EQ(s.error_code(), grpc::StatusCode::UNIMPLEMENTED) << s.error_message();
    EXPECT_NE(s.error_message().find("pg_dump"), std::string::npos) << s.error_message();
  }
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(In(30));
    v1::RestoreStoreResponse resp;
    auto writer = replicas[0].models->RestoreStore(&ctx, &resp);
    v1::StoreFileChunk chunk;
    chunk.set_data("SQLite format 3");
    writer->Write(chunk);
    writer->WritesDone();
    const grpc::Status s = writer->Finish();
    EXPECT_EQ(s.error_code(), grpc::StatusCode::UNIMPLEMENTED) << s.error_message();
    EXPECT_NE(s.error_message().find("pg_restore"), std::string::npos) << s.error_message();
  }

  // Deleted through replica 2: no replica serves the class any more.
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(In(30));
    v1::DeleteClassRequest del;
    del.set_name("person");
    v1::DeleteClassResponse resp;
    ASSERT_TRUE(replicas[2].models->DeleteClass(&ctx, del, &resp).ok());
  }
  for (size_t i = 0; i < 2; ++i) {
    int64_t served = 1;
    for (int tries = 0; tries < 3000 && served != -2; ++tries) {
      grpc::ClientContext ctx;
      ctx.set_deadline(In(60));
      v1::RecognizeScanResponse resp;
      const grpc::Status s = replicas[i].recognition->RecognizeScan(&ctx, probe, &resp);
      if (s.error_code() == grpc::StatusCode::NOT_FOUND) served = -2;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    EXPECT_EQ(served, -2) << "replica " << i << " still knows the deleted class";
  }
}

TEST(ReplicasE2eTest, HealthIsNotServingWhilePostgresIsDownAndServingWhenItIsBack) {
  using grpc::health::v1::HealthCheckResponse;
  Result<std::unique_ptr<PostgresServer>> pg = PostgresServer::Start();
  ASSERT_TRUE(pg.ok()) << pg.status().ToString();
  Result<std::string> uri = (*pg)->CreateDatabase("readiness");
  ASSERT_TRUE(uri.ok()) << uri.status().ToString();
  // Ready (ServerProcess waits for it): warmed up, store reachable.
  ServerProcess server(*uri, {"--no-seed-class"});
  ASSERT_TRUE(server.ok()) << server.log();
  EXPECT_EQ(HealthOf(server, ""), HealthCheckResponse::SERVING);
  EXPECT_EQ(HealthOf(server, "silhouette.v1.Recognition"), HealthCheckResponse::SERVING);

  // A watcher of the overall status hears each change.
  auto health = grpc::health::v1::Health::NewStub(server.Channel());
  grpc::ClientContext watch_ctx;
  auto watch = health->Watch(&watch_ctx, grpc::health::v1::HealthCheckRequest());
  HealthCheckResponse heard;
  ASSERT_TRUE(watch->Read(&heard));
  EXPECT_EQ(heard.status(), HealthCheckResponse::SERVING);

  (*pg)->Stop();
  const double down = SecondsUntilHealth(server, HealthCheckResponse::NOT_SERVING);
  EXPECT_GE(down, 0) << "still SERVING with PostgreSQL stopped\n" << server.log();
  ASSERT_TRUE(watch->Read(&heard));
  EXPECT_EQ(heard.status(), HealthCheckResponse::NOT_SERVING);
  EXPECT_NE(server.log().find("\"event\":\"not_ready\""), std::string::npos);
  // Not ready, but alive: the liveness probe must not restart it.
  EXPECT_EQ(HealthOf(server, "liveness"), HealthCheckResponse::SERVING);

  ASSERT_TRUE((*pg)->Restart().ok());
  const double back = SecondsUntilHealth(server, HealthCheckResponse::SERVING);
  EXPECT_GE(back, 0) << "not SERVING again after PostgreSQL came back\n" << server.log();
  ASSERT_TRUE(watch->Read(&heard));
  EXPECT_EQ(heard.status(), HealthCheckResponse::SERVING);
  // And it serves: the store answers through it again.
  {
    auto models = v1::Models::NewStub(server.Channel());
    grpc::ClientContext ctx;
    ctx.set_deadline(In(30));
    v1::ListClassesResponse classes;
    const grpc::Status s = models->ListClasses(&ctx, v1::ListClassesRequest(), &classes);
    EXPECT_TRUE(s.ok()) << s.error_message();
  }
  watch_ctx.TryCancel();
  std::printf(
      "NOT_SERVING %.3f s after PostgreSQL stopped, SERVING %.3f s after it was back "
      "(--store-poll-ms at its default)\n",
      down, back);
}

}  // namespace
}  // namespace silhouette
