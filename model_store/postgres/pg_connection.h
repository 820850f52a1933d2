// Thin RAII helpers over libpq (PostgreSQL's C API) for the model store, in the spirit of
// sqlite_statement.h: SQL text is always a constant and values only ever travel as
// parameters of PQexecParams (integers, floats and blobs in binary, text as bytes), and
// every result comes back in binary, so float64 and bytea values round-trip exactly.
// Also the one mapping from PostgreSQL errors (SQLSTATE) to Status.
// Not thread-safe: a PgConnection is used under PostgresStore's mutex only.
#pragma once

#include <libpq-fe.h>

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "silhouette/core/result.h"

namespace silhouette::internal {

// The built-in type OIDs the store uses (fixed by PostgreSQL's bootstrap catalogue;
// <catalog/pg_type_d.h> is not part of libpq-dev).
namespace pg_type {
constexpr Oid kBool = 16;
constexpr Oid kBytea = 17;
constexpr Oid kName = 19;
constexpr Oid kInt8 = 20;
constexpr Oid kInt2 = 21;
constexpr Oid kInt4 = 23;
constexpr Oid kText = 25;
constexpr Oid kFloat4 = 700;
constexpr Oid kFloat8 = 701;
constexpr Oid kBpchar = 1042;
constexpr Oid kVarchar = 1043;
}  // namespace pg_type

// Values for the $1, $2, ... of one statement, in order. Copies what it is given.
class PgParams {
 public:
  void AddInt(int64_t value);                     // int8
  void AddDouble(double value);                   // float8
  void AddText(std::string_view value);           // text (the server checks the encoding)
  void AddBytes(std::span<const uint8_t> value);  // bytea
  void AddNull();                                 // a NULL of a type the server infers

  int size() const { return static_cast<int>(values_.size()); }

 private:
  friend class PgConnection;
  std::vector<std::string> values_;  // each value's bytes in binary format
  std::vector<Oid> types_;
  std::vector<bool> null_;
};

// A finished statement's rows (PGresult, freed on destruction). Accessors take 0-based
// row and column numbers, which must be in range. A column of an unexpected type (a
// schema changed behind the store's back) reads as INT64_MIN / NaN, which the decoders'
// range and finiteness checks then report as DataLoss rather than crash.
class PgResult {
 public:
  explicit PgResult(PGresult* result) : result_(result, PQclear) {}

  int rows() const { return PQntuples(result_.get()); }
  int columns() const { return PQnfields(result_.get()); }
  // The server's count of rows an INSERT / UPDATE / DELETE touched.
  int64_t affected() const;
  Oid type(int col) const { return PQftype(result_.get(), col); }
  bool IsNull(int row, int col) const { return PQgetisnull(result_.get(), row, col) != 0; }
  // int2, int4, int8 or bool; NULL reads as 0.
  int64_t Int(int row, int col) const;
  // float4, float8 or an integer type; NULL reads as 0.
  double Double(int row, int col) const;
  // text-like or bytea as raw bytes; valid while this result lives.
  std::span<const uint8_t> Bytes(int row, int col) const;
  std::string Text(int row, int col) const;

 private:
  friend class PgConnection;
  std::unique_ptr<PGresult, void (*)(PGresult*)> result_;
};

class PgConnection {
 public:
  // Connects with libpq's keyword/value parameters (`keywords` and `values` of equal
  // length, without the terminating nulls; dbname may be a URI: expand_dbname is on).
  // Unavailable, with libpq's reason, when the server cannot be reached or refuses.
  static Result<PgConnection> Connect(const std::vector<std::string>& keywords,
                                      const std::vector<std::string>& values);

  PgConnection(PgConnection&&) noexcept = default;
  PgConnection& operator=(PgConnection&&) noexcept = default;
  ~PgConnection() = default;

  // Runs constant `sql`, one statement, with `params` (PQexecParams; results in binary).
  // Errors name the statement's first words and carry a code from the SQLSTATE:
  // unique_violation -> AlreadyExists, foreign_key_violation -> NotFound, other
  // integrity violations (class 23) and data exceptions (22) -> InvalidArgument;
  // lock_not_available, deadlock, serialization failure, connection exceptions (08),
  // shutdown (57P) and a broken connection -> Unavailable; insufficient_privilege ->
  // FailedPrecondition; insufficient resources (53) -> ResourceExhausted;
  // data_corrupted / index_corrupted -> DataLoss; else Internal.
  Result<PgResult> Exec(const char* sql, const PgParams& params = {});
  // Runs a constant script of several statements and no parameters (a migration) in the
  // current transaction (PQexec).
  Status ExecScript(const char* sql);

  // The database's clock, ms since the epoch: now() (the transaction's start, one value
  // for every row a write adds) with `transaction_start`, else clock_timestamp().
  Result<int64_t> NowUnixMs(bool transaction_start);

  // The server went away (or the connection broke): only Reset helps.
  bool broken() const { return PQstatus(conn_.get()) != CONNECTION_OK; }
  // Inside BEGIN ... (or a failed transaction block) rather than idle.
  bool in_transaction() const { return PQtransactionStatus(conn_.get()) != PQTRANS_IDLE; }
  // Reconnects with the same parameters (PQreset): Unavailable when that fails.
  Status Reset();
  // "database <db> on <host>:<port>", never the password: for messages.
  std::string Describe() const;

 private:
  explicit PgConnection(PGconn* conn) : conn_(conn, PQfinish) {}
  std::unique_ptr<PGconn, void (*)(PGconn*)> conn_;
};

}  // namespace silhouette::internal
