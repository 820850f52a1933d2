// The `classes` queries of the PostgreSQL store: ClassInfo with its counts, and the
// existence check the writes start with. Not thread-safe: runs on the store's
// connection, under its mutex, inside its transaction.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "model_store/model_store.h"
#include "model_store/postgres/pg_connection.h"

namespace silhouette::internal {

enum class ClassFilter { kAll, kById, kByName };

// Every class (by name in byte order, COLLATE "C", as SQLite compares), the class `id`
// or the class `name` (none or one). Counts come from SQL aggregates, so they are
// consistent with the rows they count.
Result<std::vector<ClassInfo>> QueryClasses(PgConnection& conn, ClassFilter filter, int64_t id,
                                            const std::string& name);

// NotFound "class id <id>: not found" unless the class exists. `lock` (writes only):
// takes the row FOR KEY SHARE, so a concurrent DeleteClass waits for this transaction
// instead of deadlocking with it over the rows it adds.
Status ClassMustExist(PgConnection& conn, int64_t class_id, bool lock);

}  // namespace silhouette::internal
