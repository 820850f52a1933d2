// What the PostgresStore tests share: one throw-away server per test process
// (tests/testing/postgres_server.h), a fresh database per test, and a plain libpq
// connection to look at, damage or lock what the store wrote.
#pragma once

#include <gtest/gtest.h>
#include <libpq-fe.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "model_store/postgres/postgres_store.h"
#include "tests/testing/postgres_server.h"

namespace silhouette::testing {

// The process's server, started on first use and stopped at exit; nullptr (and
// SharedPostgresStatus() says why) when it cannot start.
PostgresServer* SharedPostgres();
const Status& SharedPostgresStatus();

// A plain connection. Every call expects success (gtest failures otherwise).
class RawPg {
 public:
  explicit RawPg(const std::string& conninfo);
  RawPg(const RawPg&) = delete;
  RawPg& operator=(const RawPg&) = delete;

  // Test-only SQL text: no user data goes through here.
  void Exec(const std::string& sql);
  // The first column of the one row `sql` returns, as an integer (0 on failure).
  int64_t Int(const std::string& sql);
  // Waits up to `timeout` for a notification on `channel` (LISTEN first); true when one
  // came. Counts every notification consumed on the way into *seen when given.
  bool WaitForNotification(const std::string& channel, std::chrono::milliseconds timeout,
                           int* seen = nullptr);

 private:
  std::unique_ptr<PGconn, void (*)(PGconn*)> conn_;
};

std::unique_ptr<PostgresStore> MustOpenPostgres(const std::string& conninfo,
                                                const PostgresStore::Params& params = {});

// A fresh database on the shared server for each test, and a store on it.
class PostgresStoreTest : public ::testing::Test {
 protected:
  void SetUp() override;
  // Another empty database on the shared server; its conninfo ("" after a failure).
  std::string NewDatabase();
  ClassInfo MustCreate(const std::string& name);

  std::string conninfo_;
  std::unique_ptr<PostgresStore> store_;
};

}  // namespace silhouette::testing
