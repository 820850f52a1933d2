// The ModelStore on one SQLite database: SqlStore (sql/sql_store.h) on a SqliteSession,
// with SQLite's schema (sqlite_schema.h) and its online backup. One connection, in WAL
// mode so readers in other processes never block the writer, with foreign keys on
// (deleting a class cascades to its examples and models). Every write is one
// BEGIN IMMEDIATE transaction, rolled back on any error. Thread-safe: calls are
// serialised on the connection by a mutex; several stores (or processes) may open the
// same file, waiting up to `busy_timeout_ms` for each other's write lock. Leases expire
// by this machine's clock.
#pragma once

#include <memory>
#include <string>

#include "model_store/sql/sql_store.h"

struct sqlite3;  // <sqlite3.h>, kept out of users' includes

namespace silhouette {
namespace internal {
class SqliteSession;
}  // namespace internal

class SqliteStore : public SqlStore {
 public:
  // The schema version this code writes (PRAGMA user_version); older stores are migrated
  // forward on open, newer ones refused.
  static const int kSchemaVersion;

  struct Params {
    // How long a call waits for another connection's write lock before giving up with
    // Unavailable. Writes are short (one class's examples or one model), so seconds are
    // plenty; longer only hides a stuck writer from the caller.
    int busy_timeout_ms = 5000;
    Status Validate() const;
  };

  // Opens (creating if needed) the store at `path` (":memory:": a private in-memory
  // database) and migrates its schema forward in one transaction. InvalidArgument when
  // the file cannot be opened; DataLoss when it is not a SQLite database;
  // FailedPrecondition, leaving the file untouched, when it is another application's
  // database or has a schema newer than kSchemaVersion.
  static Result<std::unique_ptr<SqliteStore>> Open(const std::string& path, const Params& params);
  static Result<std::unique_ptr<SqliteStore>> Open(const std::string& path) {
    return Open(path, Params());
  }

  ~SqliteStore() override;

  // A consistent copy while the store serves (sqlite3_backup), and its replacement by a
  // checked backup, which moves ChangeGeneration on past both.
  Status BackupTo(const std::string& path) override;
  Status RestoreFrom(const std::string& path) override;

  // PRAGMA integrity_check and foreign_key_check; DataLoss listing the first problems.
  Status CheckIntegrity();

 private:
  SqliteStore(std::unique_ptr<internal::SqliteSession> session, std::string path);
  // Connection settings, header checks, WAL, migrations (Open's work after opening).
  Status Setup(const Params& params);
  Status Migrate();  // REQUIRES: mu_ held
  sqlite3* db();     // REQUIRES: mu_ held

  const std::string path_;
};

// ModelStore's factory (model_store.h) is SqliteStore::Open with default Params.

}  // namespace silhouette
