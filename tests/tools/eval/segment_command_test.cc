// Runs the built `silhouette-eval segment` on a fixture scan written as PCD and on a real
// 3DTK scan of the shared data: the known figures of each row, the table on stdout and in
// --output, and a failed --output write reported as an error.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "silhouette/scan/readers/scan_reader.h"
#include "tests/testing/built_binary.h"
#include "tests/testing/markdown_table.h"
#include "tests/testing/scan_fixtures.h"

namespace silhouette::eval {
namespace {

class SegmentCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("silhouette_segment_command_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    const testing::FixtureScan fixture = testing::MakeFixtureScan(testing::WallFloorBoxScene());
    ASSERT_TRUE(WritePcdBinary(fixture.scan, Path("room.pcd")).ok());
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

TEST_F(SegmentCommandTest, TableGoesToStdoutAndOutput) {
  const testing::BinaryRun run = testing::RunBuiltBinary(
      "silhouette-eval", "segment " + Path("room.pcd") + " --output " + Path("table.md"));
  ASSERT_EQ(run.exit_code, 0) << run.out;
  std::istringstream lines(run.out);
  std::string header, separator, row;
  std::getline(lines, header);
  std::getline(lines, separator);
  std::getline(lines, row);
  EXPECT_EQ(testing::MarkdownCells(header).front(), "scan");
  const std::vector<std::string> cells = testing::MarkdownCells(row);
  ASSERT_EQ(cells.size(), testing::MarkdownCells(header).size()) << row;
  // Known figures of `silhouette-eval segment room.pcd` (WallFloorBoxScene in FixtureGrid;
  // the last four columns are times): points, floor / ceiling / wall %, image, contours.
  EXPECT_TRUE(
      testing::FiguresMatch(testing::JoinColumns({cells}, {0, 1, 2, 3, 4, 5, 6, 7}),
                            {"room.pcd | 121 x 81 | 9801 | 23.1 | 0.0 | 63.3 | 65 x 90 | 1"}));
  std::ifstream in(Path("table.md"));
  std::stringstream file;
  file << in.rdbuf();
  EXPECT_EQ(file.str(), run.out);
}

TEST_F(SegmentCommandTest, RealThreeDtkScanGivesItsKnownRow) {
  const std::string scan =
      std::string(SILHOUETTE_SHARED_DATA) + "/lidar_3dtk_example_scans/scan000.3d";
  if (!std::filesystem::exists(scan)) GTEST_SKIP() << "no 3DTK scan at " << scan;
  const testing::BinaryRun run = testing::RunBuiltBinary("silhouette-eval", "segment " + scan);
  ASSERT_EQ(run.exit_code, 0) << run.out;  // data present: it must load
  // Known figures: `silhouette-eval segment ../shared/data/lidar_3dtk_example_scans/scan000.3d`.
  const std::vector<std::string> row = testing::LinesStartingWith(run.out, "| scan000.3d |");
  ASSERT_EQ(row.size(), 1u) << run.out;
  EXPECT_TRUE(testing::FiguresMatch(
      testing::JoinColumns({testing::MarkdownCells(row[0])}, {0, 1, 2, 3, 4, 5, 6, 7}),
      {"scan000.3d | 360 x 226 | 79879 | 25.8 | 8.4 | 28.2 | 725 x 469 | 21"}));
}

TEST_F(SegmentCommandTest, UnwritableOutputIsAnError) {
  const std::string bad = Path("missing") + "/table.md";
  const testing::BinaryRun run =
      testing::RunBuiltBinary("silhouette-eval", "segment " + Path("room.pcd") + " --output " + bad,
                              /*merge_stderr=*/true);
  EXPECT_EQ(run.exit_code, 1) << run.out;
  EXPECT_NE(run.out.find("error: cannot write " + bad), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("| room.pcd |"), std::string::npos) << run.out;  // stdout still has it
}

}  // namespace
}  // namespace silhouette::eval
