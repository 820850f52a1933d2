#include "model_store/postgres/pg_session.h"

#include <utility>
#include <variant>
#include <vector>

namespace silhouette::internal {
namespace {

PgParams ToPgParams(const SqlParams& params) {
  PgParams out;
  for (const SqlValue& v : params) {
    if (const int64_t* n = std::get_if<int64_t>(&v)) {
      out.AddInt(*n);
    } else if (const double* d = std::get_if<double>(&v)) {
      out.AddDouble(*d);
    } else if (const std::string* t = std::get_if<std::string>(&v)) {
      out.AddText(*t);
    } else if (const SqlBlob* b = std::get_if<SqlBlob>(&v)) {
      out.AddBytes(b->bytes);
    } else {
      out.AddNull();
    }
  }
  return out;
}

// Row `row` of `result`, each value by its column's type. A type the schema does not use
// (changed behind the store's back) is DataLoss naming the column.
Result<SqlRow> ToSqlRow(const PgResult& result, int row) {
  std::vector<SqlValue> values;
  values.reserve(result.columns());
  for (int col = 0; col < result.columns(); ++col) {
    if (result.IsNull(row, col)) {
      values.emplace_back(std::monostate{});
      continue;
    }
    switch (result.type(col)) {
      case pg_type::kBool:
      case pg_type::kInt2:
      case pg_type::kInt4:
      case pg_type::kInt8:
        values.emplace_back(result.Int(row, col));
        break;
      case pg_type::kFloat4:
      case pg_type::kFloat8:
        values.emplace_back(result.Double(row, col));
        break;
      case pg_type::kBytea: {
        const std::span<const uint8_t> bytes = result.Bytes(row, col);
        values.emplace_back(SqlBlob{{bytes.begin(), bytes.end()}});
        break;
      }
      case pg_type::kText:
      case pg_type::kVarchar:
      case pg_type::kBpchar:
      case pg_type::kName:
        values.emplace_back(result.Text(row, col));
        break;
      default:
        return Status::DataLoss("result row " + std::to_string(row) + " column " +
                                std::to_string(col) + ": unexpected type oid " +
                                std::to_string(result.type(col)));
    }
  }
  return SqlRow(std::move(values));
}

}  // namespace

std::string ToPgPlaceholders(std::string_view sql) {
  std::string out(sql);
  for (char& c : out) {
    if (c == '?') c = '$';
  }
  return out;
}

Status PgSession::Begin(Transaction kind) {
  const char* begin =
      kind == Transaction::kRead ? "BEGIN ISOLATION LEVEL REPEATABLE READ READ ONLY" : "BEGIN";
  bool reconnected = false;
  if (conn_->broken()) {
    SILHOUETTE_RETURN_IF_ERROR(conn_->Reset());
    reconnected = true;
  }
  Result<PgResult> begun = conn_->Exec(begin);
  if (!begun.ok() && conn_->broken() && !reconnected) {
    // A connection cut while idle shows only when used: reconnect once, nothing is lost.
    SILHOUETTE_RETURN_IF_ERROR(conn_->Reset());
    begun = conn_->Exec(begin);
  }
  return begun.status();
}

Status PgSession::Commit(Transaction kind) {
  if (kind == Transaction::kWrite) {
    SILHOUETTE_RETURN_IF_ERROR(conn_->Exec("NOTIFY silhouette_models").status());
  }
  Status status = conn_->Exec("COMMIT").status();
  if (!status.ok() && conn_->broken() && kind != Transaction::kRead) {
    return Status(StatusCode::kUnavailable,
                  status.message() + "; COMMIT was sent, the change may or may not be stored");
  }
  return status;
}

void PgSession::Rollback() {
  if (!conn_->broken() && conn_->in_transaction()) (void)conn_->Exec("ROLLBACK");
}

Result<PgResult> PgSession::Run(const char* sql, const SqlParams& params) {
  const std::string pg_sql = ToPgPlaceholders(sql);
  return conn_->Exec(pg_sql.c_str(), ToPgParams(params));
}

Result<SqlRows> PgSession::Query(const char* sql, const SqlParams& params) {
  SILHOUETTE_ASSIGN_OR_RETURN(const PgResult result, Run(sql, params));
  SqlRows rows;
  rows.reserve(result.rows());
  for (int i = 0; i < result.rows(); ++i) {
    SILHOUETTE_ASSIGN_OR_RETURN(SqlRow row, ToSqlRow(result, i));
    rows.push_back(std::move(row));
  }
  return rows;
}

Result<int64_t> PgSession::Execute(const char* sql, const SqlParams& params) {
  SILHOUETTE_ASSIGN_OR_RETURN(const PgResult result, Run(sql, params));
  return result.affected();
}

Result<int64_t> PgSession::NowUnixMs(bool transaction_start) {
  return conn_->NowUnixMs(transaction_start);
}

const SqlDialect& PgSession::dialect() const {
  // FOR KEY SHARE: a concurrent DeleteClass waits for a write adding rows of the class
  // instead of deadlocking with it; FOR NO KEY UPDATE: the class row a save changes.
  // COLLATE "C": byte order, as SQLite compares, whatever the database's collation.
  static const SqlDialect kPostgres{.lock_class_for_rows = " FOR KEY SHARE",
                                    .lock_class_for_update = " FOR NO KEY UPDATE",
                                    .byte_order = " COLLATE \"C\""};
  return kPostgres;
}

}  // namespace silhouette::internal
