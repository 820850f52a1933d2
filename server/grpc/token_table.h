// The bearer tokens the server accepts, with their scopes: read from the
// file given by --tokens-file, one token per line:
//   <token> <scope>[,<scope>...]   # comment
// Scopes: `recognize` (the recognition RPCs and reading class information) and `admin`
// (creating and deleting classes, adding examples, training; admin includes recognize,
// as an operator who may change the models may also query them). Blank lines and lines
// starting with '#' are skipped. Immutable after construction: thread-safe.
#pragma once

#include <map>
#include <string>
#include <string_view>

#include "silhouette/core/result.h"

namespace silhouette {

enum class Scope : int { kRecognize = 1, kAdmin = 2 };
const char* ScopeName(Scope scope);  // "recognize", "admin"

class TokenTable {
 public:
  // InvalidArgument naming the line ("tokens line 3: unknown scope 'root'") for a line
  // without a scope, an unknown scope, a token shorter than 16 characters (guessable)
  // or a token given twice; InvalidArgument too when the text holds no token.
  static Result<TokenTable> Parse(std::string_view text);
  // Parse() of the file's text; NotFound when it cannot be read.
  static Result<TokenTable> Load(const std::string& path);

  // Whether `token` is known, and whether it grants `scope`. Comparisons do not stop at
  // the first differing character (no timing hint of a near-miss).
  bool Known(std::string_view token) const;
  bool Grants(std::string_view token, Scope scope) const;
  size_t size() const { return scopes_.size(); }

 private:
  const int* Find(std::string_view token) const;
  std::map<std::string, int, std::less<>> scopes_;  // token -> bit set of Scope
};

}  // namespace silhouette
