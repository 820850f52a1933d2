// SqlSession (sql_session.h) on one libpq connection (pg_connection.h). Writes are
// BEGIN ... COMMIT; reads of several statements see one snapshot (REPEATABLE READ READ
// ONLY); a content write sends NOTIFY silhouette_models, delivered to listeners when it
// commits. Rows are stamped with the database's clock, so replicas on machines with
// skewed clocks agree. Statements' "?N" placeholders are sent as PostgreSQL's "$N";
// result values come back in binary and are carried by type (integers, float8, text,
// bytea) unchanged, float64 bit for bit.
//
// When the connection is found broken at Begin (the server restarted, an idle
// connection was cut), the session reconnects once (PQreset) and goes on; Unavailable
// when that fails. A connection lost in the middle of a transaction makes that call
// Unavailable (the server rolls the transaction back, unless COMMIT itself was lost: the
// message says so); the next call reconnects.
// Not thread-safe: used under SqlStore's mutex.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "model_store/postgres/pg_connection.h"
#include "model_store/sql/sql_session.h"

namespace silhouette::internal {

// Constant `sql` with SQLite's "?N" placeholders written as PostgreSQL's "$N" (our SQL
// has no string literals, so every '?' is a placeholder).
std::string ToPgPlaceholders(std::string_view sql);

class PgSession : public SqlSession {
 public:
  explicit PgSession(std::unique_ptr<PgConnection> conn) : conn_(std::move(conn)) {}

  Status Begin(Transaction kind) override;
  Status Commit(Transaction kind) override;
  void Rollback() override;
  Result<SqlRows> Query(const char* sql, const SqlParams& params) override;
  Result<int64_t> Execute(const char* sql, const SqlParams& params) override;
  Result<int64_t> NowUnixMs(bool transaction_start) override;
  const SqlDialect& dialect() const override;

  // The connection, for what only PostgreSQL does (migrations under an advisory lock).
  PgConnection& connection() { return *conn_; }

 private:
  Result<PgResult> Run(const char* sql, const SqlParams& params);

  std::unique_ptr<PgConnection> conn_;
};

}  // namespace silhouette::internal
