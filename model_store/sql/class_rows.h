// The `classes` queries of the store: ClassInfo with its counts, and the existence check
// the writes start with. Not thread-safe: runs on the store's session, under its mutex,
// inside its transaction.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "model_store/model_store.h"
#include "model_store/sql/sql_session.h"

namespace silhouette::internal {

// Which classes QueryClasses reads.
struct ClassFilter {
  enum class By { kAll, kId, kName };
  By by = By::kAll;
  int64_t id = 0;    // kId
  std::string name;  // kName

  static ClassFilter All() { return {}; }
  static ClassFilter Id(int64_t id) { return {By::kId, id, ""}; }
  static ClassFilter Name(std::string name) { return {By::kName, 0, std::move(name)}; }
};

// Every class (by name in byte order), the class with the id or the class with the name
// (none or one). Counts come from SQL aggregates, so they are consistent with the rows
// they count.
Result<std::vector<ClassInfo>> QueryClasses(SqlSession& session, const ClassFilter& filter);

// What a transaction holds of the class row it checks: nothing (a read), or the lock of
// a write that adds rows of the class (SqlDialect::lock_class_for_rows).
enum class ClassLock { kNone, kForRows };

// NotFound "class id <id>: not found" unless the class exists, taking the lock a write
// needs (SqlDialect) so a concurrent DeleteClass waits for this transaction instead of
// deadlocking with it over the rows it adds.
Status ClassMustExist(SqlSession& session, int64_t class_id, ClassLock lock);

}  // namespace silhouette::internal
