#include "tests/model_store/postgres_test_support.h"

#include <poll.h>

#include <atomic>
#include <string>

namespace silhouette::testing {
namespace {

struct Shared {
  std::unique_ptr<PostgresServer> server;
  Status status;
};

Shared& TheServer() {
  static Shared shared = [] {
    Shared s;
    Result<std::unique_ptr<PostgresServer>> started = PostgresServer::Start();
    if (started.ok()) {
      s.server = std::move(started).value();
    } else {
      s.status = started.status();
    }
    return s;
  }();
  return shared;
}

}  // namespace

PostgresServer* SharedPostgres() { return TheServer().server.get(); }
const Status& SharedPostgresStatus() { return TheServer().status; }

RawPg::RawPg(const std::string& conninfo) : conn_(PQconnectdb(conninfo.c_str()), PQfinish) {
  EXPECT_EQ(PQstatus(conn_.get()), CONNECTION_OK) << PQerrorMessage(conn_.get());
}

void RawPg::Exec(const std::string& sql) {
  std::unique_ptr<PGresult, void (*)(PGresult*)> r(PQexec(conn_.get(), sql.c_str()), PQclear);
  const ExecStatusType status = PQresultStatus(r.get());
  EXPECT_TRUE(status == PGRES_COMMAND_OK || status == PGRES_TUPLES_OK)
      << sql << ": " << PQerrorMessage(conn_.get());
}

int64_t RawPg::Int(const std::string& sql) {
  std::unique_ptr<PGresult, void (*)(PGresult*)> r(PQexec(conn_.get(), sql.c_str()), PQclear);
  if (PQresultStatus(r.get()) != PGRES_TUPLES_OK || PQntuples(r.get()) != 1) {
    ADD_FAILURE() << sql << ": " << PQerrorMessage(conn_.get());
    return 0;
  }
  return std::stoll(PQgetvalue(r.get(), 0, 0));
}

bool RawPg::WaitForNotification(const std::string& channel, std::chrono::milliseconds timeout,
                                int* seen) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point deadline = Clock::now() + timeout;
  while (true) {
    if (PQconsumeInput(conn_.get()) == 0) {
      ADD_FAILURE() << PQerrorMessage(conn_.get());
      return false;
    }
    bool found = false;
    while (PGnotify* n = PQnotifies(conn_.get())) {
      if (seen != nullptr) ++*seen;
      found = found || channel == n->relname;
      PQfreemem(n);
    }
    if (found) return true;
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) return false;
    pollfd fd{PQsocket(conn_.get()), POLLIN, 0};
    poll(&fd, 1, static_cast<int>(left.count()));
  }
}

std::unique_ptr<PostgresStore> MustOpenPostgres(const std::string& conninfo,
                                                const PostgresStore::Params& params) {
  Result<std::unique_ptr<PostgresStore>> store = PostgresStore::Open(conninfo, params);
  EXPECT_TRUE(store.ok()) << store.status().ToString();
  return store.ok() ? std::move(store).value() : nullptr;
}

void PostgresStoreTest::SetUp() {
  // Not a skip: the test command installs PostgreSQL, so its absence is a failure.
  ASSERT_NE(SharedPostgres(), nullptr) << SharedPostgresStatus().ToString();
  conninfo_ = NewDatabase();
  ASSERT_FALSE(conninfo_.empty());
  store_ = MustOpenPostgres(conninfo_);
  ASSERT_NE(store_, nullptr);
}

std::string PostgresStoreTest::NewDatabase() {
  static std::atomic<int> next{0};
  Result<std::string> db = SharedPostgres()->CreateDatabase("store_" + std::to_string(next++));
  EXPECT_TRUE(db.ok()) << db.status().ToString();
  return db.ok() ? *db : "";
}

ClassInfo PostgresStoreTest::MustCreate(const std::string& name) {
  Result<ClassInfo> info = store_->CreateClass(name, "a " + name);
  EXPECT_TRUE(info.ok()) << info.status().ToString();
  return info.ok() ? *info : ClassInfo{};
}

}  // namespace silhouette::testing
