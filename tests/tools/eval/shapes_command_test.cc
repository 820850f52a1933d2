// Runs the built silhouette-eval binary on three MPEG-7 classes and reads its table: the
// figures of that known run, so that a change anywhere from the GIF reader to the
// descriptors, the retrieval or the SVM shows.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/testing/built_binary.h"
#include "tests/testing/markdown_table.h"

namespace {

using silhouette::testing::BinaryRun;
using silhouette::testing::FiguresMatch;
using silhouette::testing::JoinColumns;
using silhouette::testing::LinesStartingWith;
using silhouette::testing::MarkdownCells;
using silhouette::testing::MarkdownTableAfter;
using silhouette::testing::RunBuiltBinary;

// The built silhouette-eval with `args`, stdout captured.
BinaryRun RunEval(const std::string& args) { return RunBuiltBinary("silhouette-eval", args); }

const std::string kMpeg7 = std::string(SILHOUETTE_SHARED_DATA) + "/mpeg7_ce_shape1";

// The first line of `text` that starts with `prefix`; empty if none.
std::string LineStartingWith(const std::string& text, const std::string& prefix) {
  const std::vector<std::string> lines = LinesStartingWith(text, prefix);
  return lines.empty() ? "" : lines.front();
}

TEST(ShapesCommandTest, ThreeClassesGiveTheKnownFigures) {
  if (!std::filesystem::exists(kMpeg7)) GTEST_SKIP() << "no MPEG-7 data at " << kMpeg7;
  const std::string out_file = (std::filesystem::temp_directory_path() /
                                ("silhouette_shapes_" + std::to_string(getpid()) + ".md"))
                                   .string();
  const BinaryRun run = RunEval("shapes --data " + kMpeg7 +
                                " --classes 3 --shape-context-queries-per-class 1 --threads 2 "
                                "--output " +
                                out_file);
  ASSERT_EQ(run.exit_code, 0) << run.out;  // data present: it must load
  EXPECT_NE(run.out.find("60 shapes, 3 classes"), std::string::npos) << run.out;

  EXPECT_EQ(MarkdownCells(LineStartingWith(run.out, "| descriptor |")),
            (std::vector<std::string>{"descriptor", "dims", "bull's-eye %", "LOO 1-NN %",
                                      "10-fold SVM %", "us / contour"}));
  const auto table = MarkdownTableAfter(run.out, "60 shapes, 3 classes");
  ASSERT_EQ(table.size(), 11u) << run.out;
  // Known figures: `silhouette-eval shapes --data ../shared/data/mpeg7_ce_shape1 --classes
  // 3 --shape-context-queries-per-class 1` (seed 1; threads 1 and 2 alike); the last
  // column is a time. Shape context's are estimates on its 3 queries.
  EXPECT_TRUE(
      FiguresMatch(JoinColumns(table, {0, 1, 2, 3, 4}),
                   {
                       "geometric_hu | 13 | 97.83 | 100.00 | 100.00",
                       "zernike | 42 | 99.08 | 100.00 | 100.00",
                       "eigen_css (raw [r~; c]) | 200 | 93.25 | 98.33 | 95.00",
                       "border_signature | 32 | 90.83 | 96.67 | 100.00",
                       "art | 35 | 97.67 | 100.00 | 100.00",
                       "orthogonal_art | 35 | 94.75 | 100.00 | 100.00",
                       "concatenation | 357 | 98.58 | 100.00 | 100.00",
                       "shape_context (OpenCV) | 100 points | 100.00 (± 0.00, est., 3 "
                       "queries) | 100.00 (± 0.00, est., 3 queries) | n/a",
                       "CSS (published; Mokhtarian et al., reported by Latecki et al. "
                       "2000) | – | 75.44 | – | –",
                       "shape context (published; Belongie et al. 2002) | – | 76.51 | – | –",
                       "inner-distance shape context (published; Ling & Jacobs 2007) | – "
                       "| 85.40 | – | –",
                   }));
  EXPECT_NE(table.at(7).at(5).find("per comparison"), std::string::npos);
  // The shape context queries drawn, and the SVM's grid choices, of the same run.
  EXPECT_TRUE(FiguresMatch(
      LineStartingWith(run.out, "- The vector descriptors' bull's-eye on the same 3 queries"),
      "- The vector descriptors' bull's-eye on the same 3 queries (to judge the subset; "
      "full-set figures in the table): geometric_hu 93.33, zernike 98.33, eigen_css 85.00, "
      "border_signature 95.00, art 98.33, orthogonal_art 98.33, concatenation 100.00."));
  EXPECT_NE(run.out.find("Most frequent choice: geometric_hu: C 1, gamma 0.125/dims in 7/10 "
                         "folds; zernike: C 1, gamma 0.125/dims in 10/10 folds; eigen_css: C 1, "
                         "gamma 0.5/dims in 5/10 folds; border_signature: C 1, gamma 0.5/dims "
                         "in 9/10 folds; art: C 1, gamma 0.125/dims in 7/10 folds; "
                         "orthogonal_art: C 1, gamma 0.125/dims in 9/10 folds; concatenation: "
                         "C 1, gamma 0.125/dims in 9/10 folds."),
            std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("3 queries (1 per class, seed 1) each ranked against all 60 shapes: 177 "
                         "comparisons"),
            std::string::npos)
      << run.out;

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
