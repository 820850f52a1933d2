#include "model_store/postgres/pg_model_rows.h"

#include <sqlite3.h>

#include <cctype>
#include <utility>

#include "model_store/sqlite/sqlite_statement.h"

namespace silhouette::internal {
namespace {

// The largest N of the "?N" placeholders in `sql`.
int CountPlaceholders(std::string_view sql) {
  int most = 0;
  for (size_t i = 0; i < sql.size(); ++i) {
    if (sql[i] != '?') continue;
    int n = 0;
    while (i + 1 < sql.size() && std::isdigit(static_cast<unsigned char>(sql[i + 1]))) {
      n = 10 * n + (sql[++i] - '0');
    }
    most = std::max(most, n);
  }
  return most;
}

// "SELECT ?1, ?2, ..." (with `typed`: "SELECT typeof(?1), ?1, ...").
std::string CarrierSelect(int n, bool typed) {
  std::string sql = "SELECT ";
  for (int i = 1; i <= n; ++i) {
    const std::string p = "?" + std::to_string(i);
    if (i > 1) sql += ", ";
    sql += typed ? "typeof(" + p + "), " + p : p;
  }
  return sql;
}

const std::string& InsertModelSql() {
  static const std::string sql = ToPgPlaceholders(kInsertModelSql) + " RETURNING id";
  return sql;
}

const std::string& InsertEigenspaceSql() {
  static const std::string sql = ToPgPlaceholders(kInsertEigenspaceSql);
  return sql;
}

const std::string& SelectVersionsSql() {
  static const std::string sql = ToPgPlaceholders(kSelectVersionsSql);
  return sql;
}

const std::string& ActivateVersionSql() {
  static const std::string sql = ToPgPlaceholders(kActivateVersionSql);
  return sql;
}

const std::string& PruneVersionsSql() {
  static const std::string sql = ToPgPlaceholders(kPruneVersionsSql);
  return sql;
}

}  // namespace

const char* PgSelectVersionsSql() { return SelectVersionsSql().c_str(); }
const char* PgActivateVersionSql() { return ActivateVersionSql().c_str(); }
const char* PgPruneVersionsSql() { return PruneVersionsSql().c_str(); }
const char* PgInsertModelSql() { return InsertModelSql().c_str(); }
const char* PgInsertEigenspaceSql() { return InsertEigenspaceSql().c_str(); }
const char* PgSelectActiveModelsSql() { return kSelectActiveModelsSql; }  // no placeholders

std::string ToPgPlaceholders(std::string_view sql) {
  std::string out(sql);
  for (char& c : out) {
    if (c == '?') c = '$';
  }
  return out;
}

Result<std::unique_ptr<RowCarrier>> RowCarrier::Open() {
  sqlite3* db = nullptr;
  const int rc =
      sqlite3_open_v2(":memory:", &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    sqlite3_close_v2(db);
    return Status::Internal(std::string("row carrier: cannot open SQLite in memory: ") +
                            sqlite3_errstr(rc));
  }
  return std::unique_ptr<RowCarrier>(new RowCarrier(db));
}

RowCarrier::~RowCarrier() { sqlite3_close_v2(db_); }

template <typename Bind>
Result<PgParams> RowCarrier::CarryParams(int n, const Bind& bind) {
  const std::string sql = CarrierSelect(n, /*typed=*/true);
  SILHOUETTE_ASSIGN_OR_RETURN(Statement select, Statement::Prepare(db_, sql.c_str()));
  SILHOUETTE_RETURN_IF_ERROR(bind(&select));
  SILHOUETTE_ASSIGN_OR_RETURN(const bool row, select.Step());
  if (!row) return Status::Internal("row carrier: no row");
  PgParams params;
  for (int i = 0; i < n; ++i) {
    const std::string type = select.ColumnText(2 * i);
    const int col = 2 * i + 1;
    if (type == "integer") {
      params.AddInt(select.ColumnInt(col));
    } else if (type == "real") {
      params.AddDouble(select.ColumnDouble(col));
    } else if (type == "text") {
      params.AddText(select.ColumnText(col));
    } else if (type == "blob") {
      params.AddBytes(select.ColumnBlob(col));
    } else {
      params.AddNull();  // not bound: the server's NOT NULL constraint refuses it
    }
  }
  return params;
}

Result<PgParams> RowCarrier::ModelParams(int64_t class_id, int64_t version,
                                         const DescriptorModel& model,
                                         const CombinedCalibration& calibration,
                                         const std::string& svm_yaml, int64_t created_unix_ms) {
  static const int n = CountPlaceholders(kInsertModelSql);
  return CarryParams(n, [&](Statement* insert) {
    return BindModel(class_id, version, model, calibration, svm_yaml, created_unix_ms, insert);
  });
}

Result<PgParams> RowCarrier::EigenspaceParams(int64_t model_id, const EigenCssSpace& space) {
  static const int n = CountPlaceholders(kInsertEigenspaceSql);
  return CarryParams(n, [&](Statement* insert) { return BindEigenspace(model_id, space, insert); });
}

Result<RowCarrier::ActiveModel> RowCarrier::DecodeActiveModel(const PgResult& result, int row) {
  const int n = result.columns();
  const std::string sql = CarrierSelect(n, /*typed=*/false);
  // A fresh statement per row: a NULL column is one left unbound.
  SILHOUETTE_ASSIGN_OR_RETURN(Statement carried, Statement::Prepare(db_, sql.c_str()));
  for (int col = 0; col < n; ++col) {
    if (result.IsNull(row, col)) continue;
    const int index = col + 1;
    switch (result.type(col)) {
      case pg_type::kBool:
      case pg_type::kInt2:
      case pg_type::kInt4:
      case pg_type::kInt8:
        SILHOUETTE_RETURN_IF_ERROR(carried.BindInt(index, result.Int(row, col)));
        break;
      case pg_type::kFloat4:
      case pg_type::kFloat8:
        SILHOUETTE_RETURN_IF_ERROR(carried.BindDouble(index, result.Double(row, col)));
        break;
      case pg_type::kBytea:
        SILHOUETTE_RETURN_IF_ERROR(carried.BindBlob(index, result.Bytes(row, col)));
        break;
      case pg_type::kText:
      case pg_type::kVarchar:
      case pg_type::kBpchar:
      case pg_type::kName:
        SILHOUETTE_RETURN_IF_ERROR(carried.BindText(index, result.Text(row, col)));
        break;
      default:
        return Status::DataLoss("models row " + std::to_string(result.Int(row, 0)) + " column " +
                                std::to_string(col) + ": unexpected type oid " +
                                std::to_string(result.type(col)));
    }
  }
  SILHOUETTE_ASSIGN_OR_RETURN(const bool has_row, carried.Step());
  if (!has_row) return Status::Internal("row carrier: no row");
  SILHOUETTE_ASSIGN_OR_RETURN(const ActiveModelRow head, ReadActiveModelRow(carried));
  SILHOUETTE_ASSIGN_OR_RETURN(DescriptorModel model, DecodeModelRow(carried));
  return ActiveModel{head, std::move(model)};
}

}  // namespace silhouette::internal
