#include "model_store/sql/sql_session.h"

#include <string>

namespace silhouette::internal {

Result<int64_t> InsertReturningId(SqlSession& session, const char* sql, const SqlParams& params) {
  SILHOUETTE_ASSIGN_OR_RETURN(const SqlRows rows, session.Query(sql, params));
  if (rows.size() != 1 || rows.front().IsNull(0)) {
    return Status::Internal(std::string("no id from '") + std::string(sql).substr(0, 40) + "'");
  }
  return rows.front().Int(0);
}

}  // namespace silhouette::internal
