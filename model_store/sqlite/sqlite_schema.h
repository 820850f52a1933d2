// The SQLite store's schema (the tables and their migrations: sqlite_schema.cc) and the
// header that marks a file as a silhouette store (application_id 'SILH', user_version:
// the schema version). Not thread-safe: runs on the store's connection, under its mutex.
#pragma once

#include <cstdint>

#include "silhouette/core/result.h"

struct sqlite3;

namespace silhouette::internal {

// The schema version this code writes (PRAGMA user_version).
extern const int kSqliteSchemaVersion;

// The one integer `sql` (constant, no parameters) returns.
Result<int64_t> QueryInt(sqlite3* db, const char* sql);

// Reads the header before anything writes, so a foreign or newer file stays untouched;
// `version` gets the store's schema version (0: an empty database). FailedPrecondition
// for another program's database or a schema newer than kSqliteSchemaVersion.
Status CheckHeader(sqlite3* db, int64_t* version);

// Applies the missing migration steps in order, in the caller's write transaction, so a
// store is at one version or the next, never in between.
Status MigrateSqliteSchema(sqlite3* db);

}  // namespace silhouette::internal
