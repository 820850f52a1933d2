#include "server/grpc/token_table.h"

#include <fstream>
#include <sstream>

namespace silhouette {
namespace {

constexpr size_t kMinTokenLength = 16;

int Bit(Scope s) { return 1 << static_cast<int>(s); }

// a == b without an early exit on the first difference.
bool SameText(std::string_view a, std::string_view b) {
  unsigned diff = a.size() != b.size();
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) {
    diff |= static_cast<unsigned char>(a[i]) ^ static_cast<unsigned char>(b[i]);
  }
  return diff == 0;
}

}  // namespace

const char* ScopeName(Scope scope) {
  switch (scope) {
    case Scope::kRecognize:
      return "recognize";
    case Scope::kAdmin:
      return "admin";
  }
  return "unknown";
}

Result<TokenTable> TokenTable::Parse(std::string_view text) {
  TokenTable table;
  std::istringstream in{std::string(text)};
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream fields(line);
    std::string token, scopes, extra;
    if (!(fields >> token)) continue;  // blank or comment
    const std::string at = "tokens line " + std::to_string(number) + ": ";
    if (!(fields >> scopes)) return Status::InvalidArgument(at + "a token without a scope");
    if (fields >> extra) {
      return Status::InvalidArgument(at + "unexpected '" + extra +
                                     "' after the scopes (separate scopes by commas)");
    }
    if (token.size() < kMinTokenLength) {
      return Status::InvalidArgument(at + "token shorter than " + std::to_string(kMinTokenLength) +
                                     " characters");
    }
    int bits = 0;
    std::istringstream list(scopes);
    std::string scope;
    while (std::getline(list, scope, ',')) {
      if (scope == "recognize") {
        bits |= Bit(Scope::kRecognize);
      } else if (scope == "admin") {
        bits |= Bit(Scope::kAdmin) | Bit(Scope::kRecognize);
      } else {
        return Status::InvalidArgument(at + "unknown scope '" + scope +
                                       "' (known: recognize, admin)");
      }
    }
    if (!table.scopes_.emplace(token, bits).second) {
      return Status::InvalidArgument(at + "this token was given before");
    }
  }
  if (table.scopes_.empty()) return Status::InvalidArgument("tokens: no token in the file");
  return table;
}

Result<TokenTable> TokenTable::Load(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status::NotFound("tokens file '" + path + "': cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  Result<TokenTable> table = Parse(text.str());
  if (!table.ok()) return table.status().WithPrefix(path);
  return table;
}

const int* TokenTable::Find(std::string_view token) const {
  // Every known token is compared, equal or not: the time does not say which is near.
  const int* found = nullptr;
  for (const auto& [known, bits] : scopes_) {
    if (SameText(known, token)) found = &bits;
  }
  return found;
}

bool TokenTable::Known(std::string_view token) const { return Find(token) != nullptr; }

bool TokenTable::Grants(std::string_view token, Scope scope) const {
  const int* bits = Find(token);
  return bits != nullptr && (*bits & Bit(scope)) != 0;
}

}  // namespace silhouette
