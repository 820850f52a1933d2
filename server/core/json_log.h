// The server logs one JSON object per line (spdlog, main.cc's pattern); values that come
// from outside (class names, error messages, peers) are escaped with this. Pure.
#pragma once

#include <string>

namespace silhouette {

// `s` as the inside of a JSON string: quotes, backslashes and control characters escaped.
std::string JsonEscape(const std::string& s);

}  // namespace silhouette
