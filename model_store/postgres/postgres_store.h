// The ModelStore on one PostgreSQL database, so that several server replicas share
// classes, examples and models: SqlStore (sql/sql_store.h) on a PgSession (pg_session.h:
// transactions, reconnection, the database's clock), with PostgreSQL's schema
// (pg_schema.cc). The same contract, validation, error messages, blob layout and rows
// as SqliteStore, by construction: both are SqlStore.
//
// Content writes send NOTIFY silhouette_models on commit, beside moving the generation.
// BackupTo / RestoreFrom are SQLite features: Unimplemented here (use pg_dump and
// pg_restore, which copy a live database consistently).
#pragma once

#include <memory>
#include <string>

#include "model_store/sql/sql_store.h"

namespace silhouette {
namespace internal {
class PgConnection;
class PgSession;
}  // namespace internal

class PostgresStore : public SqlStore {
 public:
  // The schema version this code writes (schema_meta.version); older databases are
  // migrated forward on open, newer ones refused.
  static const int kSchemaVersion;

  // Connection settings. Each is a default: a setting given in the conninfo itself
  // (e.g. "...?connect_timeout=3") wins.
  struct Params {
    // Seconds libpq waits for the server when connecting or reconnecting; past it,
    // Unavailable. Long enough for a database failing over, short enough that a replica
    // with a dead database says so instead of hanging its RPCs. 0 waits forever.
    int connect_timeout_s = 10;
    // How long a write waits for a lock another replica holds (the generation row that
    // orders writes, a class being deleted) before giving up with Unavailable; the
    // PostgreSQL twin of SqliteStore::Params::busy_timeout_ms. 0 waits forever.
    int lock_timeout_ms = 5000;
    // Shown in pg_stat_activity, so an operator can tell the store's connections apart.
    std::string application_name = "silhouette";
    // OK, or InvalidArgument naming the bad field.
    Status Validate() const;
  };

  // Connects to `conninfo` (a libpq URI "postgresql://user@host:port/db" or "key=value"
  // string) and migrates the schema forward in one transaction, under a transaction-level
  // advisory lock, so replicas opening an empty database at once create it once.
  // Unavailable when the server cannot be reached; FailedPrecondition, leaving the
  // database untouched, when it holds tables of our names without being a silhouette
  // store, or has a schema newer than kSchemaVersion. Messages name database, host and
  // port, never the password.
  static Result<std::unique_ptr<PostgresStore>> Open(const std::string& conninfo,
                                                     const Params& params);
  static Result<std::unique_ptr<PostgresStore>> Open(const std::string& conninfo) {
    return Open(conninfo, Params());
  }

  ~PostgresStore() override;

  // Unimplemented: pg_dump / pg_restore back up and restore a PostgreSQL store.
  Status BackupTo(const std::string& path) override;
  Status RestoreFrom(const std::string& path) override;

 private:
  explicit PostgresStore(std::unique_ptr<internal::PgSession> session);
  Status Migrate();                      // REQUIRES: mu_ held
  internal::PgConnection& connection();  // REQUIRES: mu_ held
};

}  // namespace silhouette
