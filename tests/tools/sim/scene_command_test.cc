// Runs the built `silhouette-sim scene` and reads back what it wrote: the scan through
// the library's readers, the labels file, and the table of placed objects it prints; and
// the known figures of each seeded run (objects, points, ranges, models, label counts).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>

#include "silhouette/scan/readers/scan_reader.h"
#include "silhouette/synth/synthetic_scanner.h"
#include "tests/testing/built_binary.h"
#include "tests/testing/markdown_table.h"
#include "tools/sim/scan_labels.h"

namespace silhouette::sim {
namespace {

// The built `silhouette-sim scene` on the shared data with `args`, stdout captured.
testing::BinaryRun RunSim(const std::string& args) {
  return testing::RunBuiltBinary(
      "silhouette-sim", "scene --data " + std::string(SILHOUETTE_SHARED_DATA) + " " + args);
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The lines the command printed after its first ("wrote ...", which holds times): the
// table of placed objects, header first.
std::vector<std::string> ObjectTable(const std::string& out) {
  std::vector<std::string> lines;
  std::istringstream in(out);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

// Cells per SurfaceKind (none, floor, ceiling, wall, object) of a labels file.
std::vector<int> KindCounts(const std::vector<CellLabel>& labels) {
  std::vector<int> counts(5, 0);
  for (const CellLabel& l : labels) ++counts.at(static_cast<int>(l.kind));
  return counts;
}

class SceneCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(std::string(SILHOUETTE_SHARED_DATA) +
                                 "/meshes_sweethome3d/catalog.tsv")) {
      GTEST_SKIP() << "shared meshes not present";
    }
    dir_ = std::filesystem::temp_directory_path() /
           ("silhouette_sim_scene_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

TEST_F(SceneCommandTest, WritesAScanWithMatchingLabels) {
  const testing::BinaryRun run = RunSim(
      "--seed 5 --objects 4 --require person --points-per-line 181 --lines 250 "
      "--floor tilted --out " +
      Path("a.pcd") + " --labels " + Path("a.labels"));
  ASSERT_EQ(run.exit_code, 0) << run.out;
  Result<Scan> scan = ReadScanFile(Path("a.pcd"));
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  EXPECT_EQ(scan->width, 181);
  EXPECT_EQ(scan->height, 250);
  Result<std::vector<CellLabel>> labels = ReadLabels(Path("a.labels"));
  ASSERT_TRUE(labels.ok());
  ASSERT_EQ(labels->size(), static_cast<size_t>(scan->size()));
  // Known figures of this command: the person stands hidden behind a door (0 points).
  EXPECT_NE(run.out.find("181x250, 45250 valid points;"), std::string::npos) << run.out;
  EXPECT_TRUE(testing::FiguresMatch(
      ObjectTable(run.out),
      {"instance\tclass\tpoints\trange_m\tmodel",
       "1\tperson\t0\t5.54\tperson/Reallusion__female03/female03.obj",
       "2\tdoor\t980\t2.53\tdoor/KatorLegaz__exterior-door-01/exterior-door-01.obj",
       "3\tdoor\t3369\t2.42\tdoor/Scopia__double_door_2/double_door_2.obj",
       "4\tdoor\t830\t4.01\tdoor/KatorLegaz__exterior-door-01/exterior-door-01.obj"}));
  EXPECT_EQ(KindCounts(*labels), (std::vector<int>{0, 19792, 12251, 8028, 5179}));
  // The printed table: "instance<TAB>class<TAB>points<TAB>range_m<TAB>model".
  std::map<int, std::string> printed_class;
  std::map<int, int> printed_points;
  std::istringstream lines(run.out);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream f(line);
    int id = 0, points = 0;
    std::string cls;
    if (f >> id >> cls >> points) {
      printed_class[id] = cls;
      printed_points[id] = points;
    }
  }
  ASSERT_GE(printed_class.size(), 1u);
  EXPECT_EQ(printed_class[1], "person");
  std::map<int, int> counted;
  for (int i = 0; i < scan->size(); ++i) {
    const CellLabel& l = (*labels)[i];
    EXPECT_EQ(scan->IsValid(i), l.kind != SurfaceKind::kNone) << i;
    if (l.kind == SurfaceKind::kObject) {
      ASSERT_TRUE(printed_class.count(l.instance)) << l.instance;
      EXPECT_EQ(l.class_name, printed_class[l.instance]);
      ++counted[l.instance];
    } else {
      EXPECT_EQ(l.instance, 0);
      EXPECT_EQ(l.class_name, "-");
    }
  }
  for (const auto& [id, points] : printed_points) EXPECT_EQ(counted[id], points) << id;
}

TEST_F(SceneCommandTest, SameSeedSameFilesAnd3dtkOutput) {
  const std::string args = "--seed 9 --objects 3 --points-per-line 181 --lines 250 ";
  ASSERT_EQ(RunSim(args + "--out " + Path("a.3d") + " --labels " + Path("a.labels")).exit_code, 0);
  ASSERT_EQ(RunSim(args + "--out " + Path("b.3d") + " --labels " + Path("b.labels")).exit_code, 0);
  EXPECT_TRUE(std::filesystem::exists(Path("a.pose")));
  EXPECT_EQ(ReadAll(Path("a.3d")), ReadAll(Path("b.3d")));
  EXPECT_EQ(ReadAll(Path("a.labels")), ReadAll(Path("b.labels")));
  Result<Scan> scan = ReadScanFile(Path("a.3d"));
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  EXPECT_EQ(scan->size(), 181 * 250);
}

// The printed table's objects: instance -> (class, points).
std::map<int, std::pair<std::string, int>> PrintedObjects(const std::string& out) {
  std::map<int, std::pair<std::string, int>> objects;
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream f(line);
    int id = 0, points = 0;
    std::string cls;
    if (f >> id >> cls >> points) objects[id] = {cls, points};
  }
  return objects;
}

TEST_F(SceneCommandTest, Lidar64WritesARingCloudThatReadsBackOneRowPerRing) {
  const testing::BinaryRun run =
      RunSim("--sensor lidar64 --seed 4 --objects 4 --require person --out " + Path("l.pcd") +
             " --labels " + Path("l.labels"));
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const std::string pcd = ReadAll(Path("l.pcd"));
  EXPECT_NE(pcd.find("FIELDS x y z ring\n"), std::string::npos);
  EXPECT_NE(pcd.find("HEIGHT 1\n"), std::string::npos) << "a driver's unorganized sweep";
  std::vector<int> cell_of_point;
  Result<Scan> scan = ReadScanFile(Path("l.pcd"), &cell_of_point);
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  // One row per ring, rows at the HDL-64E's elevations from the lowest up.
  ASSERT_EQ(scan->height, 64);
  EXPECT_GE(scan->width, 2048);
  EXPECT_LE(scan->width, 2 * 2048);
  const std::vector<Angle> elevations = Hdl64eElevations();
  for (int row = 0; row < scan->height; ++row) {
    std::vector<double> e;
    for (int col = 0; col < scan->width; ++col) {
      const int i = scan->Index(row, col);
      if (!scan->IsValid(i)) continue;
      const Eigen::Vector3d p = scan->points[i].cast<double>();
      e.push_back(std::atan2(p.z(), p.head<2>().norm()) * 180.0 / std::numbers::pi);
    }
    ASSERT_GT(e.size(), 100u) << "row " << row;
    std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
    EXPECT_NEAR(e[e.size() / 2], elevations[row].degrees(), 0.05) << "row " << row;
  }
  // Every point of the file has a cell of its own; the labels follow the file's points.
  Result<std::vector<CellLabel>> labels = ReadLabels(Path("l.labels"));
  ASSERT_TRUE(labels.ok());
  ASSERT_EQ(labels->size(), cell_of_point.size());
  EXPECT_EQ(scan->CountValid(), static_cast<int>(cell_of_point.size()));
  // Known figures of this command.
  EXPECT_NE(run.out.find("2048x64, 131072 valid points;"), std::string::npos) << run.out;
  EXPECT_TRUE(testing::FiguresMatch(
      ObjectTable(run.out),
      {"instance\tclass\tpoints\trange_m\tmodel",
       "1\tperson\t3227\t2.14\tperson/Reallusion__holdingMale01/holdingMale01.obj",
       "2\tchair\t609\t3.01\tchair/Scopia__chair4/chair4.obj",
       "3\tdoor\t6656\t2.65\tdoor/Scopia__glass_door/glass_door.obj",
       "4\tlamp\t0\t4.12\tlamp/Scopia__ceiling-lamp/ceiling-lamp.obj"}));
  EXPECT_EQ(KindCounts(*labels), (std::vector<int>{0, 16409, 0, 104171, 10492}));
  const auto objects = PrintedObjects(run.out);
  ASSERT_TRUE(objects.count(1));
  EXPECT_EQ(objects.at(1).first, "person");
  std::map<int, int> counted;
  int walls = 0;
  for (size_t k = 0; k < labels->size(); ++k) {
    const CellLabel& l = (*labels)[k];
    EXPECT_NE(l.kind, SurfaceKind::kNone) << "the file holds returns only";
    EXPECT_GE(cell_of_point[k], 0);
    if (l.kind == SurfaceKind::kObject) ++counted[l.instance];
    walls += l.kind == SurfaceKind::kWall;
  }
  EXPECT_GT(walls, 0) << "a room";
  for (const auto& [id, object] : objects) EXPECT_EQ(counted[id], object.second) << id;
}

TEST_F(SceneCommandTest, Lidar64OutdoorHasNoWallsNorCeiling) {
  const testing::BinaryRun run = RunSim(
      "--sensor lidar64 --outdoor --seed 2 --objects 6 "
      "--require person --out " +
      Path("o.pcd") + " --labels " + Path("o.labels"));
  ASSERT_EQ(run.exit_code, 0) << run.out;
  Result<std::vector<CellLabel>> labels = ReadLabels(Path("o.labels"));
  ASSERT_TRUE(labels.ok());
  int floor = 0, objects = 0;
  for (const CellLabel& l : *labels) {
    EXPECT_NE(l.kind, SurfaceKind::kWall);
    EXPECT_NE(l.kind, SurfaceKind::kCeiling);
    floor += l.kind == SurfaceKind::kFloor;
    objects += l.kind == SurfaceKind::kObject;
  }
  // Known figures of this command.
  EXPECT_EQ(floor, 110643);
  EXPECT_EQ(objects, 2187);
  EXPECT_NE(run.out.find("2048x64, 112830 valid points;"), std::string::npos) << run.out;
  EXPECT_TRUE(testing::FiguresMatch(
      ObjectTable(run.out),
      {"instance\tclass\tpoints\trange_m\tmodel",
       "1\tperson\t152\t14.97\tperson/KatorLegaz__male-01-suit/male-01-suit.obj",
       "2\trobot\t218\t12.34\trobot/RobotExpressive_bindpose.obj",
       "3\tdoor\t718\t11.03\tdoor/KatorLegaz__exterior-door-03/exterior-door-03.obj",
       "4\ttable\t36\t11.93\ttable/KatorLegaz__cafe-table/cafe-table.obj",
       "5\tdesk\t513\t6.06\tdesk/BlendSwap-CC-0__lbDesk/lbDesk.obj",
       "6\tdesk\t550\t6.92\tdesk/Scopia__kids_desk_table/kids_desk_table.obj"}));
}

TEST_F(SceneCommandTest, BadArgumentsFail) {
  EXPECT_NE(RunSim("--floor bumpy --out " + Path("x.pcd")).exit_code, 0);
  EXPECT_NE(RunSim("--lines 1 --out " + Path("x.pcd")).exit_code, 0);
  EXPECT_NE(RunSim("--require unicorn --out " + Path("x.pcd")).exit_code, 0);
  EXPECT_NE(RunSim("--sensor sonar --out " + Path("x.pcd")).exit_code, 0);
  EXPECT_FALSE(std::filesystem::exists(Path("x.pcd")));
}

}  // namespace
}  // namespace silhouette::sim
