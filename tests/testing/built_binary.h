// Runs one of the build's own programs (silhouette-eval, silhouette-sim) the way a user
// would, for the command tests of tests/tools. The test target must define
// SILHOUETTE_BIN_DIR (silhouette_test in tests/CMakeLists.txt does).
#pragma once

#include <string>

namespace silhouette::testing {

struct BinaryRun {
  // The program's exit code; -1 when it could not be started or did not exit normally.
  int exit_code = -1;
  // What it wrote to stdout, and to stderr too when asked for.
  std::string out;
};

// Runs `SILHOUETTE_BIN_DIR/<binary> <args>` through the shell (`args` is shell text:
// quote paths with spaces) and waits for it. stderr is discarded unless
// `merge_stderr`, which appends it to `out` as it comes.
BinaryRun RunBuiltBinary(const std::string& binary, const std::string& args,
                         bool merge_stderr = false);

}  // namespace silhouette::testing
