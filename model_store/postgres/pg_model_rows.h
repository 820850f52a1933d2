// model_rows.h's `models` / `eigenspaces` rows on PostgreSQL, without a second copy of
// their mapping. model_rows.h binds and decodes those rows through SQLite's Statement;
// the PostgreSQL store carries each row through a private in-memory SQLite connection
// instead: BindModel / BindEigenspace bind a "SELECT ?1, ..." whose values (with their
// SQLite types) become PgParams, and each PostgreSQL result row is bound into such a
// SELECT for ReadActiveModelRow / DecodeModelRow, so one decoder, with its DataLoss
// checks naming table, row and column, serves both stores. Values cross unchanged:
// integers as int64, float64 bit for bit, text and blobs as bytes.
// (A backend-neutral row interface in model_rows.h would make the carrier unnecessary.)
// Not thread-safe: one RowCarrier per store, used under the store's mutex.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "model_store/model_rows.h"
#include "model_store/postgres/pg_connection.h"
#include "silhouette/classify/class_model.h"

struct sqlite3;

namespace silhouette::internal {

// model_rows.h's SQL with PostgreSQL's $N placeholders; the insert into `models` also
// returns the new row's id.
const char* PgInsertModelSql();
const char* PgInsertEigenspaceSql();
const char* PgSelectActiveModelsSql();
const char* PgSelectVersionsSql();
const char* PgActivateVersionSql();
const char* PgPruneVersionsSql();

// SQLite's "?N" placeholders of constant `sql` written as PostgreSQL's "$N" (our SQL has
// no string literals, so every '?' is a placeholder).
std::string ToPgPlaceholders(std::string_view sql);

class RowCarrier {
 public:
  // Internal when SQLite cannot open an in-memory database.
  static Result<std::unique_ptr<RowCarrier>> Open();
  ~RowCarrier();
  RowCarrier(const RowCarrier&) = delete;
  RowCarrier& operator=(const RowCarrier&) = delete;

  // The parameters of PgInsertModelSql / PgInsertEigenspaceSql, as BindModel /
  // BindEigenspace bind them. REQUIRES: ValidateModel passed.
  Result<PgParams> ModelParams(int64_t class_id, int64_t version, const DescriptorModel& model,
                               const CombinedCalibration& calibration, const std::string& svm_yaml,
                               int64_t created_unix_ms);
  Result<PgParams> EigenspaceParams(int64_t model_id, const EigenCssSpace& space);

  // Row `row` of PgSelectActiveModelsSql's result: its head and the decoded model, or
  // DecodeModelRow's DataLoss.
  struct ActiveModel {
    ActiveModelRow head;
    DescriptorModel model;
  };
  Result<ActiveModel> DecodeActiveModel(const PgResult& result, int row);

 private:
  explicit RowCarrier(sqlite3* db) : db_(db) {}
  // Prepares "SELECT typeof(?1), ?1, ..., typeof(?n), ?n"; `bind` fills it; the values
  // come back as PgParams of the matching types.
  template <typename Bind>
  Result<PgParams> CarryParams(int n, const Bind& bind);

  sqlite3* db_;  // owned: an in-memory database holding no tables
};

}  // namespace silhouette::internal
