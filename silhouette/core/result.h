// A value or an error Status (C++20 has no std::expected; after abseil's StatusOr).
// Accessing the value of an error Result is a programming error (asserts).
#pragma once

#include <cassert>
#include <utility>
#include <variant>

#include "silhouette/core/status.h"

namespace silhouette {

template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}        // NOLINT: implicit by design
  Result(Status status) : v_(std::move(status)) {  // NOLINT
    assert(!std::get<Status>(v_).ok() && "Result built from an OK Status has no value");
  }

  bool ok() const { return std::holds_alternative<T>(v_); }
  // OK when a value is held.
  Status status() const { return ok() ? Status::Ok() : std::get<Status>(v_); }

  T& value() & {
    assert(ok());
    return std::get<T>(v_);
  }
  const T& value() const& {
    assert(ok());
    return std::get<T>(v_);
  }
  T&& value() && {
    assert(ok());
    return std::get<T>(std::move(v_));
  }

  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

 private:
  std::variant<T, Status> v_;
};

}  // namespace silhouette

#define SILHOUETTE_CONCAT_INNER(a, b) a##b
#define SILHOUETTE_CONCAT(a, b) SILHOUETTE_CONCAT_INNER(a, b)
// SILHOUETTE_ASSIGN_OR_RETURN(auto x, MakeX()); returns the error Status on failure.
#define SILHOUETTE_ASSIGN_OR_RETURN(lhs, expr) \
  SILHOUETTE_ASSIGN_OR_RETURN_IMPL(SILHOUETTE_CONCAT(_result_, __LINE__), lhs, expr)
#define SILHOUETTE_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                                     \
  if (!tmp.ok()) return tmp.status();                    \
  lhs = std::move(tmp).value()
