// SqliteStore: opening a file (header, WAL, migrations: sqlite_schema.h) and what only
// SQLite does (online backup and restore, integrity checks); everything else is
// SqlStore's.
#include "model_store/sqlite/sqlite_store.h"

#include <sqlite3.h>

#include <filesystem>
#include <memory>
#include <utility>

#include "model_store/sqlite/sqlite_schema.h"
#include "model_store/sqlite/sqlite_session.h"
#include "model_store/sqlite/sqlite_statement.h"

namespace silhouette {
namespace {

using internal::CheckHeader;
using internal::ExecConstant;
using internal::QueryInt;
using internal::SqliteError;
using internal::Statement;
using internal::Transaction;

}  // namespace

const int SqliteStore::kSchemaVersion = internal::kSqliteSchemaVersion;

Status SqliteStore::Params::Validate() const {
  if (busy_timeout_ms < 0) return Status::InvalidArgument("busy_timeout_ms: negative");
  return Status::Ok();
}

Result<std::unique_ptr<SqliteStore>> SqliteStore::Open(const std::string& path,
                                                       const Params& params) {
  SILHOUETTE_RETURN_IF_ERROR(params.Validate());
  if (path.empty()) return Status::InvalidArgument("model store path: empty");
  const std::string where = "model store '" + path + "'";
  sqlite3* db = nullptr;
  // NOMUTEX: the store's own mutex serialises every use of the connection.
  const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX;
  const int rc = sqlite3_open_v2(path.c_str(), &db, flags, nullptr);
  if (rc != SQLITE_OK) {
    Status status = Status::InvalidArgument(
        where + ": cannot open: " + (db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc)));
    sqlite3_close_v2(db);
    return status;
  }
  std::unique_ptr<SqliteStore> store(
      new SqliteStore(std::make_unique<internal::SqliteSession>(db), path));
  Status status = store->Setup(params);
  if (!status.ok()) return status.WithPrefix(where);
  return Result<std::unique_ptr<SqliteStore>>(std::move(store));
}

Result<std::unique_ptr<ModelStore>> OpenSqliteStore(const std::string& path) {
  SILHOUETTE_ASSIGN_OR_RETURN(std::unique_ptr<SqliteStore> store, SqliteStore::Open(path));
  return Result<std::unique_ptr<ModelStore>>(std::move(store));
}

SqliteStore::SqliteStore(std::unique_ptr<internal::SqliteSession> session, std::string path)
    : SqlStore(std::move(session)), path_(std::move(path)) {}

SqliteStore::~SqliteStore() = default;

sqlite3* SqliteStore::db() { return static_cast<internal::SqliteSession&>(session()).db(); }

Status SqliteStore::Setup(const Params& params) {
  std::lock_guard<std::mutex> lock(mu_);
  sqlite3* const connection = db();
  // Connection settings first: none of them writes to the file.
  sqlite3_extended_result_codes(connection, 1);
  const int rc = sqlite3_busy_timeout(connection, params.busy_timeout_ms);
  if (rc != SQLITE_OK) return SqliteError(connection, rc, "busy_timeout");
  SILHOUETTE_RETURN_IF_ERROR(ExecConstant(connection, "PRAGMA foreign_keys = ON"));
  SILHOUETTE_ASSIGN_OR_RETURN(const int64_t foreign_keys,
                              QueryInt(connection, "PRAGMA foreign_keys"));
  if (foreign_keys != 1) {
    return Status::FailedPrecondition("this SQLite has no foreign keys (cascades need them)");
  }
  int64_t version = 0;
  SILHOUETTE_RETURN_IF_ERROR(CheckHeader(connection, &version));
  if (path_ != ":memory:") {
    // WAL: readers keep their snapshot while one writer appends, across processes too.
    // The mode is kept in the file, so this is a no-op after the first open.
    SILHOUETTE_ASSIGN_OR_RETURN(Statement wal,
                                Statement::Prepare(connection, "PRAGMA journal_mode = WAL"));
    SILHOUETTE_ASSIGN_OR_RETURN(const bool row, wal.Step());
    const std::string mode = row ? wal.ColumnText(0) : "";
    if (mode != "wal") {
      return Status::FailedPrecondition("cannot use WAL journal mode (got '" + mode + "')");
    }
  }
  // synchronous stays FULL (SQLite's default): writes are rare and a trained model must
  // survive a power cut once SaveModel has returned.
  if (version == internal::kSqliteSchemaVersion) return Status::Ok();
  return Migrate();
}

Status SqliteStore::Migrate() {
  return InTransaction(Transaction::kLease, [&] { return internal::MigrateSqliteSchema(db()); });
}

namespace {

// Problems PRAGMA integrity_check and foreign_key_check report on `db` (at most 5,
// "; "-separated), and their count.
Result<std::pair<int, std::string>> IntegrityProblems(sqlite3* db) {
  std::string problems;
  int count = 0;
  const auto note = [&](const std::string& what) {
    if (++count <= 5) problems += (problems.empty() ? "" : "; ") + what;
  };
  {
    SILHOUETTE_ASSIGN_OR_RETURN(Statement check, Statement::Prepare(db, "PRAGMA integrity_check"));
    while (true) {
      SILHOUETTE_ASSIGN_OR_RETURN(const bool row, check.Step());
      if (!row) break;
      const std::string line = check.ColumnText(0);
      if (line != "ok") note(line);
    }
  }
  SILHOUETTE_ASSIGN_OR_RETURN(Statement fk, Statement::Prepare(db, "PRAGMA foreign_key_check"));
  while (true) {
    SILHOUETTE_ASSIGN_OR_RETURN(const bool row, fk.Step());
    if (!row) break;
    note(fk.ColumnText(0) + " row " + fk.ColumnText(1) + " references a missing " +
         fk.ColumnText(2) + " row");
  }
  return std::make_pair(count, problems);
}

// Copies every page of `from` into `to` in one step (sqlite3_backup).
Status CopyDatabase(sqlite3* from, sqlite3* to, const std::string& what) {
  sqlite3_backup* backup = sqlite3_backup_init(to, "main", from, "main");
  if (backup == nullptr) return SqliteError(to, sqlite3_errcode(to), what);
  const int step = sqlite3_backup_step(backup, -1);
  const int finish = sqlite3_backup_finish(backup);
  if (step != SQLITE_DONE) return SqliteError(to, step, what);
  if (finish != SQLITE_OK) return SqliteError(to, finish, what);
  return Status::Ok();
}

}  // namespace

Status SqliteStore::BackupTo(const std::string& path) {
  if (path.empty() || path == ":memory:") {
    return Status::InvalidArgument("backup path: must name a new file");
  }
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) {
    return Status::InvalidArgument("backup path '" + path + "': exists (not overwritten)");
  }
  sqlite3* dest = nullptr;
  if (sqlite3_open_v2(path.c_str(), &dest, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    const std::string why = dest != nullptr ? sqlite3_errmsg(dest) : "out of memory";
    sqlite3_close_v2(dest);
    std::filesystem::remove(path, ec);
    return Status::InvalidArgument("backup path '" + path + "': cannot create: " + why);
  }
  Status copied;
  {
    std::lock_guard<std::mutex> lock(mu_);
    copied = CopyDatabase(db(), dest, "backup to '" + path + "'");
  }
  sqlite3_close_v2(dest);
  if (!copied.ok()) {
    std::filesystem::remove(path, ec);
    return Status::InvalidArgument(copied.message());
  }
  return Status::Ok();
}

Status SqliteStore::RestoreFrom(const std::string& path) {
  const std::string where = "restore from '" + path + "'";
  sqlite3* src = nullptr;
  if (sqlite3_open_v2(path.c_str(), &src, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    const std::string why = src != nullptr ? sqlite3_errmsg(src) : "out of memory";
    sqlite3_close_v2(src);
    return Status::InvalidArgument(where + ": cannot open: " + why);
  }
  std::unique_ptr<sqlite3, int (*)(sqlite3*)> closer(src, sqlite3_close_v2);
  int64_t version = 0;
  Status header = CheckHeader(src, &version);
  if (!header.ok()) return Status::InvalidArgument(where + ": " + header.message());
  if (version == 0) return Status::InvalidArgument(where + ": an empty database, not a store");
  Result<std::pair<int, std::string>> problems = IntegrityProblems(src);
  if (!problems.ok()) return Status::InvalidArgument(where + ": " + problems.status().message());
  if (problems->first > 0) {
    return Status::InvalidArgument(where + ": " + std::to_string(problems->first) +
                                   " problem(s): " + problems->second);
  }
  std::lock_guard<std::mutex> lock(mu_);
  SILHOUETTE_ASSIGN_OR_RETURN(const int64_t generation,
                              QueryInt(db(), "SELECT value FROM store_generation"));
  Status copied = CopyDatabase(src, db(), where);
  if (!copied.ok()) return Status::InvalidArgument(copied.message());
  if (version < internal::kSqliteSchemaVersion) SILHOUETTE_RETURN_IF_ERROR(Migrate());
  // The backup's counter may be behind this store's: move past both, so that servers
  // polling ChangeGeneration see the restore as a change.
  return InTransaction(Transaction::kLease, [&]() -> Status {
    return session()
        .Execute("UPDATE store_generation SET value = max(value, ?1) + 1",
                 {internal::SqlInt(generation)})
        .status();
  });
}

Status SqliteStore::CheckIntegrity() {
  std::lock_guard<std::mutex> lock(mu_);
  SILHOUETTE_ASSIGN_OR_RETURN(const auto problems, IntegrityProblems(db()));
  if (problems.first == 0) return Status::Ok();
  return Status::DataLoss("model store '" + path_ + "': " + std::to_string(problems.first) +
                          " problem(s): " + problems.second);
}

}  // namespace silhouette
