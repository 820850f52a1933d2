#include "tools/eval/report_output.h"

#include <fstream>

namespace silhouette::eval {

bool PrintReport(const std::string& markdown, const std::string& path, std::ostream& out,
                 std::ostream& err) {
  out << markdown;
  if (path.empty()) return true;
  std::ofstream file(path);
  file << markdown;
  file.close();  // flushes: a full disk shows here, not in the destructor
  if (!file) {
    err << "error: cannot write " << path << "\n";
    return false;
  }
  return true;
}

}  // namespace silhouette::eval
