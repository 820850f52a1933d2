// SqlSession (sql_session.h) on one SQLite connection. Writes are BEGIN IMMEDIATE (the
// database's write lock taken up front, waiting up to the connection's busy timeout for
// another process's writer), reads BEGIN (one snapshot, kept under WAL while another
// process writes). Rows are stamped with this machine's clock.
// Not thread-safe: used under SqlStore's mutex.
#pragma once

#include "model_store/sql/sql_session.h"

struct sqlite3;

namespace silhouette::internal {

class SqliteSession : public SqlSession {
 public:
  // Takes `db` (open, configured) and closes it when destroyed.
  explicit SqliteSession(sqlite3* db) : db_(db) {}
  ~SqliteSession() override;
  SqliteSession(const SqliteSession&) = delete;
  SqliteSession& operator=(const SqliteSession&) = delete;

  Status Begin(Transaction kind) override;
  Status Commit(Transaction kind) override;
  void Rollback() override;
  Result<SqlRows> Query(const char* sql, const SqlParams& params) override;
  Result<int64_t> Execute(const char* sql, const SqlParams& params) override;
  Result<int64_t> NowUnixMs(bool transaction_start) override;
  const SqlDialect& dialect() const override;

  // The connection, for what only SQLite does (headers, migrations, backups).
  sqlite3* db() const { return db_; }

 private:
  sqlite3* db_;  // owned
};

}  // namespace silhouette::internal
