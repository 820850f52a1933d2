// Thin RAII helpers over SQLite's C API for the model store: a prepared statement whose
// SQL text is always a constant and whose values only ever arrive through bound
// parameters, and the one mapping from SQLite result codes to Status.
// Not thread-safe: used under SqliteStore's mutex, on its one connection.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "model_store/sql/sql_value.h"
#include "silhouette/core/result.h"

namespace silhouette::internal {

// "<what>: <SQLite's message>" with a code for `rc` (an extended result code):
// BUSY / LOCKED -> Unavailable (another writer held the lock past the busy timeout),
// CORRUPT / NOTADB -> DataLoss, FULL -> ResourceExhausted, CONSTRAINT_UNIQUE /
// PRIMARYKEY -> AlreadyExists, CONSTRAINT_FOREIGNKEY -> NotFound, IOERR / CANTOPEN /
// READONLY -> Unavailable, anything else Internal.
Status SqliteError(sqlite3* db, int rc, std::string_view what);

// Runs constant SQL with no parameters ("BEGIN IMMEDIATE", a migration script).
Status ExecConstant(sqlite3* db, const char* sql);

class Statement {
 public:
  // Prepares constant `sql` on `db`.
  static Result<Statement> Prepare(sqlite3* db, const char* sql);

  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement();  // finalizes

  // 1-based parameter index; the value is copied into SQLite.
  Status BindInt(int index, int64_t value);
  Status BindDouble(int index, double value);
  Status BindText(int index, std::string_view value);
  Status BindBlob(int index, std::span<const uint8_t> value);
  // Binds params[i] to ?(i + 1), each by its type (a monostate as NULL).
  Status BindAll(const SqlParams& params);

  // true while a row is available, false once done.
  Result<bool> Step();
  // Steps a statement that yields no row (INSERT / UPDATE / DELETE) to completion, then
  // resets it so it can be bound and run again.
  Status Run();
  // Back to the start; bindings are kept until rebound.
  void Reset();

  // Columns of the current row, 0-based. A NULL blob or text reads as empty.
  int64_t ColumnInt(int col) const;
  double ColumnDouble(int col) const;
  std::string ColumnText(int col) const;
  // Valid until the next Step / Reset.
  std::span<const uint8_t> ColumnBlob(int col) const;
  bool ColumnIsNull(int col) const;
  // Every column of the current row, by SQLite's type of each value.
  SqlRow Row() const;

 private:
  Statement(sqlite3* db, sqlite3_stmt* stmt) : db_(db), stmt_(stmt) {}
  Status BindResult(int rc, int index) const;
  // The statement's first words, for messages.
  std::string Describe() const;

  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
};

}  // namespace silhouette::internal
