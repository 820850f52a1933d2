// PostgresStore: connecting, and the schema and its migrations (pg_schema.h);
// everything else is SqlStore's.
#include "model_store/postgres/postgres_store.h"

#include <utility>

#include "model_store/postgres/pg_connection.h"
#include "model_store/postgres/pg_schema.h"
#include "model_store/postgres/pg_session.h"

namespace silhouette {

const int PostgresStore::kSchemaVersion = internal::kPgSchemaVersion;

Status PostgresStore::Params::Validate() const {
  if (connect_timeout_s < 0) return Status::InvalidArgument("connect_timeout_s: negative");
  if (lock_timeout_ms < 0) return Status::InvalidArgument("lock_timeout_ms: negative");
  if (application_name.size() > 63) {
    return Status::InvalidArgument("application_name: longer than 63 bytes");
  }
  for (const char c : application_name) {
    if (c < 0x20 || c > 0x7e) {
      return Status::InvalidArgument("application_name: only printable ASCII");
    }
  }
  return Status::Ok();
}

Result<std::unique_ptr<PostgresStore>> PostgresStore::Open(const std::string& conninfo,
                                                           const Params& params) {
  SILHOUETTE_RETURN_IF_ERROR(params.Validate());
  if (conninfo.empty()) return Status::InvalidArgument("PostgreSQL conninfo: empty");
  // Our defaults come before dbname, whose expansion (the conninfo) overrides them;
  // client_encoding comes after: the store sends and expects UTF-8.
  SILHOUETTE_ASSIGN_OR_RETURN(
      internal::PgConnection conn,
      internal::PgConnection::Connect(
          {"connect_timeout", "application_name", "options", "dbname", "client_encoding"},
          {std::to_string(params.connect_timeout_s), params.application_name,
           "-c lock_timeout=" + std::to_string(params.lock_timeout_ms), conninfo, "UTF8"}));
  const std::string where = "model store (" + conn.Describe() + ")";
  std::unique_ptr<PostgresStore> store(new PostgresStore(std::make_unique<internal::PgSession>(
      std::make_unique<internal::PgConnection>(std::move(conn)))));
  {
    std::lock_guard<std::mutex> lock(store->mu_);
    const Status migrated = store->Migrate();
    if (!migrated.ok()) return migrated.WithPrefix(where);
  }
  return Result<std::unique_ptr<PostgresStore>>(std::move(store));
}

PostgresStore::PostgresStore(std::unique_ptr<internal::PgSession> session)
    : SqlStore(std::move(session)) {}

internal::PgConnection& PostgresStore::connection() {
  return static_cast<internal::PgSession&>(session()).connection();
}

PostgresStore::~PostgresStore() = default;

Status PostgresStore::Migrate() {
  return InTransaction(internal::Transaction::kLease,
                       [&] { return internal::MigratePgSchema(connection()); });
}

Status PostgresStore::BackupTo(const std::string&) {
  return Status::Unimplemented(
      "backup: not available for a PostgreSQL store (a SQLite-only feature); back the "
      "database up with pg_dump");
}

Status PostgresStore::RestoreFrom(const std::string&) {
  return Status::Unimplemented(
      "restore: not available for a PostgreSQL store (a SQLite-only feature); restore a "
      "pg_dump backup with pg_restore");
}

}  // namespace silhouette
