// OpenModelStore (model_store.h): picks the back end from the location's form.
#include <string_view>

#include "model_store/model_store.h"
#include "model_store/postgres_store.h"

namespace silhouette {

bool IsPostgresLocation(const std::string& location) {
  const std::string_view where = location;
  return where.starts_with("postgresql://") || where.starts_with("postgres://");
}

std::string LocationForLogs(const std::string& location) {
  if (!IsPostgresLocation(location)) return location;
  // scheme://user:password@host...: the password runs from the first ':' after the
  // scheme to the '@' of the authority.
  const size_t start = location.find("://") + 3;
  const size_t at = location.find('@', start);
  const size_t slash = location.find('/', start);
  if (at == std::string::npos || (slash != std::string::npos && slash < at)) return location;
  const size_t colon = location.find(':', start);
  if (colon == std::string::npos || colon > at) return location;
  return location.substr(0, colon + 1) + "***" + location.substr(at);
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
