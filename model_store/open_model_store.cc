// OpenModelStore (model_store.h): picks the back end from the location's form.
#include <string_view>

#include "model_store/model_store.h"
#include "model_store/postgres/postgres_store.h"

namespace silhouette {

bool IsPostgresLocation(const std::string& location) {
  const std::string_view where = location;
  return where.starts_with("postgresql://") || where.starts_with("postgres://");
}

std::string LocationForLogs(const std::string& location) {
  if (!IsPostgresLocation(location)) return location;
  std::string out = location;
  // scheme://user:password@host...: the password runs from the first ':' after the
  // scheme to the '@' of the authority.
  const size_t start = out.find("://") + 3;
  const size_t at = out.find('@', start);
  const size_t end_of_authority = out.find_first_of("/?", start);
  if (at != std::string::npos && (end_of_authority == std::string::npos || at < end_of_authority)) {
    const size_t colon = out.find(':', start);
    if (colon != std::string::npos && colon < at)
      out = out.substr(0, colon + 1) + "***" + out.substr(at);
  }
  // libpq also takes the password as a query parameter: ...?sslmode=require&password=p.
  const size_t query = out.find('?');
  if (query == std::string::npos) return out;
  size_t key = query + 1;
  while (key < out.size()) {
    size_t next = out.find('&', key);
    if (next == std::string::npos) next = out.size();
    if (out.compare(key, 9, "password=") == 0 && key + 9 <= next) {
      out = out.substr(0, key + 9) + "***" + out.substr(next);
      next = key + 9 + 3;
    }
    key = next + 1;
  }
  return out;
}

Result<std::unique_ptr<ModelStore>> OpenModelStore(const std::string& location) {
  if (IsPostgresLocation(location)) {
    SILHOUETTE_ASSIGN_OR_RETURN(std::unique_ptr<PostgresStore> store,
                                PostgresStore::Open(location));
    return Result<std::unique_ptr<ModelStore>>(std::move(store));
  }
  return OpenSqliteStore(location);
}

}  // namespace silhouette
