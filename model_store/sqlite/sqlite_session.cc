#include "model_store/sqlite/sqlite_session.h"

#include <sqlite3.h>

#include <chrono>

#include "model_store/sqlite/sqlite_statement.h"

namespace silhouette::internal {

SqliteSession::~SqliteSession() { sqlite3_close_v2(db_); }

Status SqliteSession::Begin(Transaction kind) {
  return ExecConstant(db_, kind == Transaction::kRead ? "BEGIN" : "BEGIN IMMEDIATE");
}

Status SqliteSession::Commit(Transaction) { return ExecConstant(db_, "COMMIT"); }

void SqliteSession::Rollback() {
  // After some failures SQLite has already rolled back: only roll back what is open.
  if (!sqlite3_get_autocommit(db_)) (void)ExecConstant(db_, "ROLLBACK");
}

Result<SqlRows> SqliteSession::Query(const char* sql, const SqlParams& params) {
  SILHOUETTE_ASSIGN_OR_RETURN(Statement st, Statement::Prepare(db_, sql));
  SILHOUETTE_RETURN_IF_ERROR(st.BindAll(params));
  SqlRows rows;
  while (true) {
    SILHOUETTE_ASSIGN_OR_RETURN(const bool row, st.Step());
    if (!row) break;
    rows.push_back(st.Row());
  }
  return rows;
}

Result<int64_t> SqliteSession::Execute(const char* sql, const SqlParams& params) {
  SILHOUETTE_ASSIGN_OR_RETURN(Statement st, Statement::Prepare(db_, sql));
  SILHOUETTE_RETURN_IF_ERROR(st.BindAll(params));
  SILHOUETTE_RETURN_IF_ERROR(st.Run());
  return sqlite3_changes64(db_);
}

Result<int64_t> SqliteSession::NowUnixMs(bool) {
  using namespace std::chrono;
  return duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count();
}

const SqlDialect& SqliteSession::dialect() const {
  // BEGIN IMMEDIATE already holds the whole database's write lock; BINARY, SQLite's
  // default collation, compares bytes.
  static const SqlDialect kSqlite{};
  return kSqlite;
}

}  // namespace silhouette::internal
