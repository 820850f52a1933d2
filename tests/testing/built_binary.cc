#include "tests/testing/built_binary.h"

#include <sys/wait.h>

#include <cstdio>

namespace silhouette::testing {

BinaryRun RunBuiltBinary(const std::string& binary, const std::string& args, bool merge_stderr) {
  const std::string cmd = std::string(SILHOUETTE_BIN_DIR) + "/" + binary + " " + args +
                          (merge_stderr ? " 2>&1" : " 2>/dev/null");
  BinaryRun run;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return run;
  char buf[4096];
  size_t got;
  while ((got = fread(buf, 1, sizeof(buf), pipe)) > 0) run.out.append(buf, got);
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

}  // namespace silhouette::testing
