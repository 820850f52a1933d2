#include "model_store/sqlite/sqlite_statement.h"

#include <utility>
#include <vector>

namespace silhouette::internal {

Status SqliteError(sqlite3* db, int rc, std::string_view what) {
  std::string message(what);
  message += ": ";
  // sqlite3_errmsg describes the connection's last error, which is `rc` when called
  // straight after the failing call (we hold the connection's mutex throughout).
  message += db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  switch (rc) {
    case SQLITE_CONSTRAINT_UNIQUE:
    case SQLITE_CONSTRAINT_PRIMARYKEY:
      return Status::AlreadyExists(message);
    case SQLITE_CONSTRAINT_FOREIGNKEY:
      return Status::NotFound(message);
    default:
      break;
  }
  switch (rc & 0xff) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
    case SQLITE_IOERR:
    case SQLITE_CANTOPEN:
    case SQLITE_READONLY:
      return Status(StatusCode::kUnavailable, message);
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      return Status::DataLoss(message);
    case SQLITE_FULL:
      return Status::ResourceExhausted(message);
    default:
      return Status::Internal(message);
  }
}

Status ExecConstant(sqlite3* db, const char* sql) {
  char* error = nullptr;
  const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &error);
  if (rc == SQLITE_OK) return Status::Ok();
  std::string what = std::string("sqlite exec '") + std::string(sql).substr(0, 40) + "'";
  Status status = SqliteError(db, sqlite3_extended_errcode(db), what);
  sqlite3_free(error);  // the same text as sqlite3_errmsg
  return status;
}

Result<Statement> Statement::Prepare(sqlite3* db, const char* sql) {
  sqlite3_stmt* stmt = nullptr;
  const int rc = sqlite3_prepare_v2(db, sql, -1, &stmt, nullptr);
  if (rc != SQLITE_OK) {
    sqlite3_finalize(stmt);
    return SqliteError(db, rc,
                       std::string("sqlite prepare '") + std::string(sql).substr(0, 40) + "'");
  }
  return Statement(db, stmt);
}

Statement::Statement(Statement&& other) noexcept
    : db_(other.db_), stmt_(std::exchange(other.stmt_, nullptr)) {}

Statement& Statement::operator=(Statement&& other) noexcept {
  if (this != &other) {
    sqlite3_finalize(stmt_);
    db_ = other.db_;
    stmt_ = std::exchange(other.stmt_, nullptr);
  }
  return *this;
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

std::string Statement::Describe() const { return std::string(sqlite3_sql(stmt_)).substr(0, 40); }

Status Statement::BindResult(int rc, int index) const {
  if (rc == SQLITE_OK) return Status::Ok();
  return SqliteError(db_, rc, "sqlite bind " + std::to_string(index) + " of '" + Describe() + "'");
}

Status Statement::BindInt(int index, int64_t value) {
  return BindResult(sqlite3_bind_int64(stmt_, index, value), index);
}

Status Statement::BindDouble(int index, double value) {
  return BindResult(sqlite3_bind_double(stmt_, index, value), index);
}

Status Statement::BindText(int index, std::string_view value) {
  return BindResult(
      sqlite3_bind_text64(stmt_, index, value.data(), value.size(), SQLITE_TRANSIENT, SQLITE_UTF8),
      index);
}

Status Statement::BindBlob(int index, std::span<const uint8_t> value) {
  // A zero-length blob must still be a BLOB, not NULL: give SQLite a valid pointer.
  static const uint8_t kEmpty = 0;
  const void* data = value.empty() ? &kEmpty : value.data();
  return BindResult(sqlite3_bind_blob64(stmt_, index, data, value.size(), SQLITE_TRANSIENT), index);
}

Status Statement::BindAll(const SqlParams& params) {
  for (size_t i = 0; i < params.size(); ++i) {
    const int index = static_cast<int>(i) + 1;
    const SqlValue& v = params[i];
    Status bound;
    if (const int64_t* n = std::get_if<int64_t>(&v)) {
      bound = BindInt(index, *n);
    } else if (const double* d = std::get_if<double>(&v)) {
      bound = BindDouble(index, *d);
    } else if (const std::string* t = std::get_if<std::string>(&v)) {
      bound = BindText(index, *t);
    } else if (const SqlBlob* b = std::get_if<SqlBlob>(&v)) {
      bound = BindBlob(index, b->bytes);
    } else {
      bound = BindResult(sqlite3_bind_null(stmt_, index), index);
    }
    SILHOUETTE_RETURN_IF_ERROR(bound);
  }
  return Status::Ok();
}

Result<bool> Statement::Step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  return SqliteError(db_, sqlite3_extended_errcode(db_), "sqlite step '" + Describe() + "'");
}

Status Statement::Run() {
  Result<bool> row = Step();
  Reset();
  if (!row.ok()) return row.status();
  return Status::Ok();
}

void Statement::Reset() { sqlite3_reset(stmt_); }

int64_t Statement::ColumnInt(int col) const { return sqlite3_column_int64(stmt_, col); }

double Statement::ColumnDouble(int col) const { return sqlite3_column_double(stmt_, col); }

std::string Statement::ColumnText(int col) const {
  const unsigned char* text = sqlite3_column_text(stmt_, col);
  const int bytes = sqlite3_column_bytes(stmt_, col);
  if (text == nullptr) return {};
  return std::string(reinterpret_cast<const char*>(text), static_cast<size_t>(bytes));
}

std::span<const uint8_t> Statement::ColumnBlob(int col) const {
  const void* data = sqlite3_column_blob(stmt_, col);
  const int bytes = sqlite3_column_bytes(stmt_, col);
  if (data == nullptr || bytes <= 0) return {};
  return {static_cast<const uint8_t*>(data), static_cast<size_t>(bytes)};
}

bool Statement::ColumnIsNull(int col) const {
  return sqlite3_column_type(stmt_, col) == SQLITE_NULL;
}

SqlRow Statement::Row() const {
  const int n = sqlite3_column_count(stmt_);
  std::vector<SqlValue> values;
  values.reserve(n);
  for (int col = 0; col < n; ++col) {
    switch (sqlite3_column_type(stmt_, col)) {
      case SQLITE_INTEGER:
        values.emplace_back(ColumnInt(col));
        break;
      case SQLITE_FLOAT:
        values.emplace_back(ColumnDouble(col));
        break;
      case SQLITE_TEXT:
        values.emplace_back(ColumnText(col));
        break;
      case SQLITE_BLOB: {
        const std::span<const uint8_t> blob = ColumnBlob(col);
        values.emplace_back(SqlBlob{{blob.begin(), blob.end()}});
        break;
      }
      default:
        values.emplace_back(std::monostate{});
    }
  }
  return SqlRow(std::move(values));
}

}  // namespace silhouette::internal
