#include "model_store/sql/sql_value.h"

#include <limits>
#include <utility>

namespace silhouette::internal {

SqlValue SqlInt(int64_t value) { return value; }
SqlValue SqlReal(double value) { return value; }
SqlValue SqlText(std::string value) { return value; }
SqlValue SqlBytes(std::vector<uint8_t> value) { return SqlBlob{std::move(value)}; }

const SqlValue* SqlRow::At(int col) const {
  if (col < 0 || col >= size()) return nullptr;
  return &values_[col];
}

bool SqlRow::IsNull(int col) const {
  const SqlValue* v = At(col);
  return v == nullptr || std::holds_alternative<std::monostate>(*v);
}

int64_t SqlRow::Int(int col) const {
  if (IsNull(col)) return 0;
  const int64_t* v = std::get_if<int64_t>(At(col));
  return v != nullptr ? *v : std::numeric_limits<int64_t>::min();
}

double SqlRow::Double(int col) const {
  if (IsNull(col)) return 0;
  const SqlValue& v = *At(col);
  if (const double* d = std::get_if<double>(&v)) return *d;
  if (const int64_t* i = std::get_if<int64_t>(&v)) return static_cast<double>(*i);
  return std::numeric_limits<double>::quiet_NaN();
}

std::string SqlRow::Text(int col) const {
  if (IsNull(col)) return "";
  const SqlValue& v = *At(col);
  if (const std::string* s = std::get_if<std::string>(&v)) return *s;
  if (const SqlBlob* b = std::get_if<SqlBlob>(&v)) return {b->bytes.begin(), b->bytes.end()};
  return "";
}

std::span<const uint8_t> SqlRow::Blob(int col) const {
  if (IsNull(col)) return {};
  const SqlValue& v = *At(col);
  if (const SqlBlob* b = std::get_if<SqlBlob>(&v)) return b->bytes;
  if (const std::string* s = std::get_if<std::string>(&v)) {
    return {reinterpret_cast<const uint8_t*>(s->data()), s->size()};
  }
  return {};
}

}  // namespace silhouette::internal
