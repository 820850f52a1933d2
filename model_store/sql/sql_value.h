// The values that travel between the model store and a SQL back end, whatever the back
// end: statement parameters and result rows of 64-bit integers, float64, UTF-8 text
// and blobs (the four types both schemas use, NOT NULL everywhere but in outer joins
// and aggregates). A row is read through accessors that never fail: a NULL, or a column
// of a type the query did not promise (a schema changed behind the store's back), reads
// as a value the decoders' range and finiteness checks then report as DataLoss, so a
// damaged row never crashes. Plain values: thread-compatible.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <variant>
#include <vector>

namespace silhouette::internal {

struct SqlBlob {
  std::vector<uint8_t> bytes;
};

// NULL (monostate), INTEGER, REAL, TEXT or BLOB.
using SqlValue = std::variant<std::monostate, int64_t, double, std::string, SqlBlob>;

// The values of "?1", "?2", ... of one statement, in order.
using SqlParams = std::vector<SqlValue>;

SqlValue SqlInt(int64_t value);
SqlValue SqlReal(double value);
SqlValue SqlText(std::string value);
SqlValue SqlBytes(std::vector<uint8_t> value);

// One result row. Columns are 0-based; one past the row reads as NULL.
class SqlRow {
 public:
  SqlRow() = default;
  explicit SqlRow(std::vector<SqlValue> values) : values_(std::move(values)) {}

  int size() const { return static_cast<int>(values_.size()); }
  bool IsNull(int col) const;
  // An integer; NULL reads as 0, another type as INT64_MIN.
  int64_t Int(int col) const;
  // A real, or an integer converted; NULL reads as 0, another type as NaN.
  double Double(int col) const;
  // Text, or a blob's bytes; NULL and another type read as "".
  std::string Text(int col) const;
  // A blob, or text's bytes; NULL and another type read as empty. Valid while the row
  // lives.
  std::span<const uint8_t> Blob(int col) const;

 private:
  const SqlValue* At(int col) const;
  std::vector<SqlValue> values_;
};

using SqlRows = std::vector<SqlRow>;

}  // namespace silhouette::internal
