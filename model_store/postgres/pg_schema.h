// The PostgreSQL store's schema and its migrations (the tables: pg_schema.cc's head).
// Not thread-safe: runs on the store's connection, under its mutex.
#pragma once

#include "model_store/postgres/pg_connection.h"
#include "silhouette/core/status.h"

namespace silhouette::internal {

// The schema version this code writes (schema_meta.version).
extern const int kPgSchemaVersion;

// Brings the database to kPgSchemaVersion. REQUIRES: inside a transaction (BEGIN) that
// the caller commits on OK and rolls back otherwise. Takes a transaction-level advisory
// lock first, so that stores opening one database at once migrate it one after the
// other, each later one finding the work done. FailedPrecondition, changing nothing,
// when the database holds tables of the store's names without being a silhouette store
// or has a newer schema; DataLoss for a nonsensical schema_meta.
Status MigratePgSchema(PgConnection& conn);

}  // namespace silhouette::internal
