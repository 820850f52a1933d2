// How every silhouette-eval command hands over its markdown report: to stdout, and to
// the --output file when one is given. One place, so a failed write is never silent.
#pragma once

#include <iostream>
#include <ostream>
#include <string>

namespace silhouette::eval {

// Writes `markdown` to `out`, then, when `path` is not empty, to the file `path`
// (created or truncated). Returns false, after "error: cannot write <path>" on `err`,
// when the file cannot be opened or written (missing folder, no permission, a folder
// of that name, disk full); `out` has the report either way.
bool PrintReport(const std::string& markdown, const std::string& path,
                 std::ostream& out = std::cout, std::ostream& err = std::cerr);

}  // namespace silhouette::eval
