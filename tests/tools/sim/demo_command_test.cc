// Runs the built `silhouette-sim demo` (the analytic demo rooms of silhouette/synth) and
// reads back what it wrote: the scan, the person's indices, and the known figures of a
// seeded room.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "silhouette/scan/readers/scan_reader.h"
#include "tests/testing/built_binary.h"

namespace silhouette::sim {
namespace {

class DemoCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("silhouette_sim_demo_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

TEST_F(DemoCommandTest, SeededRoomGivesItsKnownFigures) {
  const testing::BinaryRun run = testing::RunBuiltBinary(
      "silhouette-sim",
      "demo --index 3 --seed 77 --points-per-line 181 --lines 250 --indices --out " +
          Path("d.pcd"));
  ASSERT_EQ(run.exit_code, 0) << run.out;
  // Known figures: `silhouette-sim demo --index 3 --seed 77 --points-per-line 181 --lines
  // 250 --indices` (the room is closed: every cell has a return).
  EXPECT_EQ(run.out, "wrote " + Path("d.pcd") +
                         ": 181x250, 45250 valid points, 724 person points in .indices\n");
  Result<Scan> scan = ReadScanFile(Path("d.pcd"));
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  EXPECT_EQ(scan->width, 181);
  EXPECT_EQ(scan->height, 250);
  std::ifstream in(Path("d.pcd.indices"));
  std::vector<int> person;
  for (int i = 0; in >> i;) person.push_back(i);
  ASSERT_EQ(person.size(), 724u);
  // Where the person stands and how far the room reaches (1 cm range noise, seeded), to
  // 10 um (a few 1e-6 of these metres): a change of the scene or the scanner moves them.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int i : person) centroid += scan->points[i].cast<double>();
  centroid /= static_cast<double>(person.size());
  double mean_range = 0;
  for (int i = 0; i < scan->size(); ++i) mean_range += scan->points[i].cast<double>().norm();
  mean_range /= scan->size();
  EXPECT_EQ(person.front(), 18748);
  EXPECT_EQ(person.back(), 33776);
  const Eigen::Vector3d known(2.3156613, 0.80034086, 0.47436653);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(centroid[a], known[a], 1e-5) << a;
  EXPECT_NEAR(mean_range, 3.0946952, 1e-5);
}

TEST_F(DemoCommandTest, OutputIsRequired) {
  EXPECT_NE(testing::RunBuiltBinary("silhouette-sim", "demo --index 3").exit_code, 0);
}

}  // namespace
}  // namespace silhouette::sim
