// Runs the built silhouette-eval binary on three MPEG-7 classes and reads its table.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/testing/built_binary.h"
#include "tests/testing/markdown_table.h"

namespace {

using silhouette::testing::BinaryRun;
using silhouette::testing::MarkdownCells;
using silhouette::testing::RunBuiltBinary;

// The built silhouette-eval with `args`, stdout captured.
BinaryRun RunEval(const std::string& args) { return RunBuiltBinary("silhouette-eval", args); }

// The leading number of a cell ("93.25 (est., 3 queries)" -> 93.25); false if none.
bool LeadingNumber(const std::string& cell, double* v) {
  char* end = nullptr;
  *v = std::strtod(cell.c_str(), &end);
  return end != cell.c_str();
}

TEST(ShapesCommandTest, ThreeClassesGiveATableOfPercentages) {
  const std::string out_file = (std::filesystem::temp_directory_path() /
                                ("silhouette_shapes_" + std::to_string(getpid()) + ".md"))
                                   .string();
  const BinaryRun run = RunEval("shapes --data " + std::string(SILHOUETTE_SHARED_DATA) +
                                "/mpeg7_ce_shape1 --classes 3 --shape-context-queries-per-class 1 "
                                "--threads 2 --output " +
                                out_file);
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(run.out.find("60 shapes, 3 classes"), std::string::npos) << run.out;

  std::istringstream lines(run.out);
  std::string line;
  bool header = false;
  int measured = 0, unavailable = 0;
  bool shape_context = false, eigen_css = false;
  while (std::getline(lines, line)) {
    if (line.rfind("| descriptor |", 0) == 0) {
      header = true;
      EXPECT_EQ(MarkdownCells(line),
                (std::vector<std::string>{"descriptor", "dims", "bull's-eye %", "LOO 1-NN %",
                                          "10-fold SVM %", "us / contour"}));
      continue;
    }
    if (!header || line.rfind("| ", 0) != 0) continue;
    const std::vector<std::string> cells = MarkdownCells(line);
    ASSERT_EQ(cells.size(), 6u) << line;
    if (cells[0].find("published") != std::string::npos) continue;
    if (cells[2].find("unavailable") != std::string::npos) {
      ++unavailable;
      continue;
    }
    ASSERT_EQ(cells[2].find("failed"), std::string::npos) << line;
    double v = 0;
    for (int c : {2, 3}) {
      ASSERT_TRUE(LeadingNumber(cells[c], &v)) << line;
      EXPECT_GE(v, 0) << line;
      EXPECT_LE(v, 100) << line;
    }
    if (cells[0].rfind("shape_context", 0) == 0) {
      shape_context = true;
      EXPECT_NE(cells[2].find("est., 3 queries"), std::string::npos) << line;
      EXPECT_NE(cells[5].find("per comparison"), std::string::npos) << line;
    } else {
      ASSERT_TRUE(LeadingNumber(cells[4], &v)) << line;
      EXPECT_GE(v, 0) << line;
      EXPECT_LE(v, 100) << line;
      eigen_css = eigen_css || cells[0].rfind("eigen_css", 0) == 0;
    }
    ++measured;
  }
  EXPECT_TRUE(header) << run.out;
  EXPECT_TRUE(shape_context) << run.out;
  EXPECT_TRUE(eigen_css) << run.out;  // the first descriptor the library had
  // Six descriptors and the concatenation, shape context, each measured or unavailable.
  EXPECT_EQ(measured + unavailable, 8) << run.out;
  EXPECT_NE(run.out.find("76.51"), std::string::npos);

  std::ifstream written(out_file);
  std::stringstream file;
  file << written.rdbuf();
  EXPECT_EQ(file.str(), run.out);
  std::filesystem::remove(out_file);
}

TEST(ShapesCommandTest, DataFolderIsRequired) {
  EXPECT_NE(RunEval("shapes").exit_code, 0);
  EXPECT_NE(RunEval("shapes --data /nonexistent/folder").exit_code, 0);
}

}  // namespace
