// One connection of a SQL back end (SQLite, PostgreSQL) as the shared store (sql_store.h)
// uses it: transactions, constant statements with bound parameters, the clock rows are
// stamped with, and the few phrases in which the two dialects differ. Statements are
// written once, in the dialect both accept, with "?N" placeholders (a back end that
// numbers them otherwise rewrites them; the SQL has no string literals). Errors carry
// the back end's mapping to codes: a unique violation is AlreadyExists, a foreign key
// violation NotFound, a lock not granted in time or a lost connection Unavailable,
// corruption DataLoss.
// Not thread-safe: used under SqlStore's mutex.
#pragma once

#include <cstdint>
#include <string>

#include "model_store/sql/sql_value.h"
#include "silhouette/core/result.h"

namespace silhouette::internal {

// kRead: a read-only snapshot over several statements. kWrite: a content write, which
// moves the store's change generation (model_store.h ChangeGeneration). kLease: a write
// that does not (leases, migrations).
enum class Transaction { kRead, kWrite, kLease };

// Where the two dialects differ, as suffixes of otherwise shared statements.
struct SqlDialect {
  // After "SELECT ... FROM classes WHERE id = ?1" in a write that adds rows of the
  // class: keeps a concurrent delete of the class from deadlocking with it.
  const char* lock_class_for_rows = "";
  // After the same select in a write that changes the class row (a new active version).
  const char* lock_class_for_update = "";
  // After "ORDER BY c.name": names in byte order whatever the database's collation.
  const char* byte_order = "";
};

class SqlSession {
 public:
  virtual ~SqlSession() = default;

  // BEGIN, in the back end's form for `kind`: writes take the write lock first, so two
  // writers never deadlock upgrading. A back end may reconnect here, before anything ran.
  virtual Status Begin(Transaction kind) = 0;
  // COMMIT (a content write announces itself to listeners first, where the back end can).
  // Unavailable, saying so, when the connection broke while COMMIT was on its way.
  virtual Status Commit(Transaction kind) = 0;
  // ROLLBACK when a transaction is still open; its own error would hide the one that
  // matters, so it has none.
  virtual void Rollback() = 0;

  // Runs one constant statement with `params`; the rows it returns (a SELECT, or an
  // INSERT ... RETURNING).
  virtual Result<SqlRows> Query(const char* sql, const SqlParams& params) = 0;
  // Runs one constant statement that returns no rows; how many rows it changed.
  virtual Result<int64_t> Execute(const char* sql, const SqlParams& params) = 0;

  // The time, ms since the epoch, rows written now are stamped with and leases expire
  // by: the transaction's start with `transaction_start` (one value for every row a
  // write adds) where the back end has one, else now.
  virtual Result<int64_t> NowUnixMs(bool transaction_start) = 0;

  virtual const SqlDialect& dialect() const = 0;
};

}  // namespace silhouette::internal

namespace silhouette::internal {

// Runs an "INSERT ... RETURNING id" of one row; the new row's id.
Result<int64_t> InsertReturningId(SqlSession& session, const char* sql, const SqlParams& params);

}  // namespace silhouette::internal
