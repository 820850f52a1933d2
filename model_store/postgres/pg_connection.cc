#include "model_store/postgres/pg_connection.h"

#include <bit>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <utility>

namespace silhouette::internal {
namespace {

constexpr int kBinary = 1;  // libpq's format code for parameters and results

std::string BigEndianBytes(uint64_t value, int bytes) {
  std::string out(static_cast<size_t>(bytes), '\0');
  for (int i = bytes - 1; i >= 0; --i, value >>= 8) out[i] = static_cast<char>(value & 0xff);
  return out;
}

uint64_t FromBigEndian(const char* p, int bytes) {
  uint64_t value = 0;
  for (int i = 0; i < bytes; ++i) value = (value << 8) | static_cast<uint8_t>(p[i]);
  return value;
}

// libpq's messages end in a newline (several lines for some); one line reads better
// inside ours.
std::string OneLine(const char* text) {
  std::string s = text != nullptr ? text : "";
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  for (char& c : s) {
    if (c == '\n') c = ' ';
  }
  return s.empty() ? "unknown error" : s;
}

Status PgError(PGconn* conn, const PGresult* result, std::string_view what) {
  const char* primary =
      result != nullptr ? PQresultErrorField(result, PG_DIAG_MESSAGE_PRIMARY) : nullptr;
  std::string message(what);
  message += ": ";
  message += OneLine(primary != nullptr ? primary : PQerrorMessage(conn));
  if (PQstatus(conn) != CONNECTION_OK) {
    return Status(StatusCode::kUnavailable, message + " (connection to PostgreSQL lost)");
  }
  const char* sqlstate = result != nullptr ? PQresultErrorField(result, PG_DIAG_SQLSTATE) : nullptr;
  const std::string_view state = sqlstate != nullptr ? sqlstate : "";
  const auto in_class = [&](std::string_view prefix) { return state.starts_with(prefix); };
  if (state == "23505") return Status::AlreadyExists(message);  // unique_violation
  if (state == "23503") return Status::NotFound(message);       // foreign_key_violation
  if (in_class("23") || in_class("22")) return Status::InvalidArgument(message);
  // lock_not_available (lock_timeout), deadlock_detected, serialization_failure: another
  // writer held what this one needed; connection exceptions and server shutdown.
  if (state == "55P03" || state == "40P01" || state == "40001" || in_class("08") ||
      in_class("57P")) {
    return Status(StatusCode::kUnavailable, message);
  }
  // insufficient_privilege: e.g. a user without CREATE on the schema (PostgreSQL 15's
  // default for public) cannot migrate; the database must be set up for it.
  if (state == "42501") return Status::FailedPrecondition(message);
  if (in_class("53")) return Status::ResourceExhausted(message);
  if (state == "XX001" || state == "XX002") return Status::DataLoss(message);
  return Status::Internal(message);
}

std::string FirstWords(const char* sql) {
  std::string s(sql, strnlen(sql, 40));
  for (char& c : s) {
    if (c == '\n') c = ' ';
  }
  return s;
}

}  // namespace

// ---- PgParams -------------------------------------------------------------------------

void PgParams::AddInt(int64_t value) {
  values_.push_back(BigEndianBytes(static_cast<uint64_t>(value), 8));
  types_.push_back(pg_type::kInt8);
  null_.push_back(false);
}

void PgParams::AddDouble(double value) {
  values_.push_back(BigEndianBytes(std::bit_cast<uint64_t>(value), 8));
  types_.push_back(pg_type::kFloat8);
  null_.push_back(false);
}

void PgParams::AddText(std::string_view value) {
  values_.emplace_back(value);  // text's binary format is its bytes
  types_.push_back(pg_type::kText);
  null_.push_back(false);
}

void PgParams::AddBytes(std::span<const uint8_t> value) {
  values_.emplace_back(reinterpret_cast<const char*>(value.data()), value.size());
  types_.push_back(pg_type::kBytea);
  null_.push_back(false);
}

void PgParams::AddNull() {
  values_.emplace_back();
  types_.push_back(0);  // unspecified: the server infers it from the statement
  null_.push_back(true);
}

// ---- PgResult -------------------------------------------------------------------------

int64_t PgResult::affected() const {
  const char* count = PQcmdTuples(result_.get());
  return count != nullptr && *count != '\0' ? std::strtoll(count, nullptr, 10) : 0;
}

int64_t PgResult::Int(int row, int col) const {
  if (IsNull(row, col)) return 0;
  const char* p = PQgetvalue(result_.get(), row, col);
  const int n = PQgetlength(result_.get(), row, col);
  constexpr int64_t kBad = std::numeric_limits<int64_t>::min();
  switch (type(col)) {
    case pg_type::kBool:
      return n == 1 ? (p[0] != 0 ? 1 : 0) : kBad;
    case pg_type::kInt2:
      return n == 2 ? static_cast<int16_t>(FromBigEndian(p, 2)) : kBad;
    case pg_type::kInt4:
      return n == 4 ? static_cast<int32_t>(FromBigEndian(p, 4)) : kBad;
    case pg_type::kInt8:
      return n == 8 ? static_cast<int64_t>(FromBigEndian(p, 8)) : kBad;
    default:
      return kBad;
  }
}

double PgResult::Double(int row, int col) const {
  if (IsNull(row, col)) return 0;
  const char* p = PQgetvalue(result_.get(), row, col);
  const int n = PQgetlength(result_.get(), row, col);
  constexpr double kBad = std::numeric_limits<double>::quiet_NaN();
  switch (type(col)) {
    case pg_type::kFloat8:
      return n == 8 ? std::bit_cast<double>(FromBigEndian(p, 8)) : kBad;
    case pg_type::kFloat4:
      return n == 4 ? std::bit_cast<float>(static_cast<uint32_t>(FromBigEndian(p, 4))) : kBad;
    case pg_type::kBool:
    case pg_type::kInt2:
    case pg_type::kInt4:
    case pg_type::kInt8:
      return static_cast<double>(Int(row, col));
    default:
      return kBad;
  }
}

std::span<const uint8_t> PgResult::Bytes(int row, int col) const {
  if (IsNull(row, col)) return {};
  const char* p = PQgetvalue(result_.get(), row, col);
  const int n = PQgetlength(result_.get(), row, col);
  return {reinterpret_cast<const uint8_t*>(p), static_cast<size_t>(n)};
}

std::string PgResult::Text(int row, int col) const {
  const std::span<const uint8_t> bytes = Bytes(row, col);
  return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

// ---- PgConnection ---------------------------------------------------------------------

Result<PgConnection> PgConnection::Connect(const std::vector<std::string>& keywords,
                                           const std::vector<std::string>& values) {
  if (keywords.size() != values.size()) {
    return Status::Internal("postgres connect: keywords and values differ in length");
  }
  std::vector<const char*> k, v;
  for (size_t i = 0; i < keywords.size(); ++i) {
    k.push_back(keywords[i].c_str());
    v.push_back(values[i].c_str());
  }
  k.push_back(nullptr);
  v.push_back(nullptr);
  PGconn* raw = PQconnectdbParams(k.data(), v.data(), /*expand_dbname=*/1);
  if (raw == nullptr) return Status::ResourceExhausted("postgres connect: out of memory");
  PgConnection conn(raw);
  // NOTICEs would go to stderr, beside the server's JSON log; nothing the store sends
  // relies on them.
  PQsetNoticeProcessor(
      raw, [](void*, const char*) {}, nullptr);
  if (PQstatus(raw) != CONNECTION_OK) {
    return Status(StatusCode::kUnavailable,
                  conn.Describe() + ": cannot connect: " + OneLine(PQerrorMessage(raw)));
  }
  return conn;
}

Result<PgResult> PgConnection::Exec(const char* sql, const PgParams& params) {
  const int n = params.size();
  std::vector<const char*> values(static_cast<size_t>(n));
  std::vector<int> lengths(static_cast<size_t>(n));
  std::vector<int> formats(static_cast<size_t>(n), kBinary);
  for (int i = 0; i < n; ++i) {
    values[i] = params.null_[i] ? nullptr : params.values_[i].data();
    lengths[i] = static_cast<int>(params.values_[i].size());
  }
  PgResult result(PQexecParams(conn_.get(), sql, n, params.types_.data(), values.data(),
                               lengths.data(), formats.data(), kBinary));
  const PGresult* raw = result.result_.get();
  const ExecStatusType status = raw != nullptr ? PQresultStatus(raw) : PGRES_FATAL_ERROR;
  if (status == PGRES_COMMAND_OK || status == PGRES_TUPLES_OK) return result;
  return PgError(conn_.get(), raw, "postgres '" + FirstWords(sql) + "'");
}

Status PgConnection::ExecScript(const char* sql) {
  PgResult result(PQexec(conn_.get(), sql));
  const PGresult* raw = result.result_.get();
  const ExecStatusType status = raw != nullptr ? PQresultStatus(raw) : PGRES_FATAL_ERROR;
  if (status == PGRES_COMMAND_OK || status == PGRES_TUPLES_OK) return Status::Ok();
  return PgError(conn_.get(), raw, "postgres script '" + FirstWords(sql) + "'");
}

Result<int64_t> PgConnection::NowUnixMs(bool transaction_start) {
  SILHOUETTE_ASSIGN_OR_RETURN(
      const PgResult now,
      Exec(transaction_start ? "SELECT (extract(epoch FROM now()) * 1000)::bigint"
                             : "SELECT (extract(epoch FROM clock_timestamp()) * 1000)::bigint"));
  return now.Int(0, 0);
}

Status PgConnection::Reset() {
  PQreset(conn_.get());
  if (!broken()) return Status::Ok();
  return Status(StatusCode::kUnavailable,
                Describe() + ": reconnect failed: " + OneLine(PQerrorMessage(conn_.get())));
}

std::string PgConnection::Describe() const {
  const auto or_unknown = [](const char* s) {
    return std::string(s != nullptr && *s != '\0' ? s : "?");
  };
  return "PostgreSQL database " + or_unknown(PQdb(conn_.get())) + " on " +
         or_unknown(PQhost(conn_.get())) + ":" + or_unknown(PQport(conn_.get()));
}

}  // namespace silhouette::internal
