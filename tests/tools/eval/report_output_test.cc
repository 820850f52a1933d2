#include "tools/eval/report_output.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace silhouette::eval {
namespace {

const std::string kReport = "| a | b |\n|---|---|\n| 1 | 2 |\n";

std::filesystem::path TempPath(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("report_output_test_" + std::to_string(::getpid()) + "_" + name);
}

TEST(PrintReportTest, PrintsAndWritesTheSameText) {
  const std::filesystem::path path = TempPath("ok.md");
  std::ostringstream out, err;
  EXPECT_TRUE(PrintReport(kReport, path.string(), out, err));
  EXPECT_EQ(out.str(), kReport);
  EXPECT_EQ(err.str(), "");
  std::ifstream in(path);
  std::stringstream file;
  file << in.rdbuf();
  EXPECT_EQ(file.str(), kReport);
  std::filesystem::remove(path);
}

TEST(PrintReportTest, NoPathOnlyPrints) {
  std::ostringstream out, err;
  EXPECT_TRUE(PrintReport(kReport, "", out, err));
  EXPECT_EQ(out.str(), kReport);
  EXPECT_EQ(err.str(), "");
}

TEST(PrintReportTest, UnwritablePathFailsWithAnError) {
  const std::filesystem::path dir = TempPath("dir");
  std::filesystem::create_directories(dir);
  // A missing folder, and a folder where the file should be.
  for (const std::string& path : {(dir / "missing" / "table.md").string(), dir.string()}) {
    SCOPED_TRACE(path);
    std::ostringstream out, err;
    EXPECT_FALSE(PrintReport(kReport, path, out, err));
    EXPECT_EQ(out.str(), kReport);  // stdout has the report either way
    EXPECT_EQ(err.str(), "error: cannot write " + path + "\n");
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "missing"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace silhouette::eval
