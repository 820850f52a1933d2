// Runs the built `silhouette-sim scene` and reads back what it wrote: the scan through
// the library's readers, the labels file, and the table of placed objects it prints.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "silhouette/scan/readers/scan_reader.h"
#include "tests/testing/built_binary.h"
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

TEST_F(SceneCommandTest, BadArgumentsFail) {
  EXPECT_NE(RunSim("--floor bumpy --out " + Path("x.pcd")).exit_code, 0);
  EXPECT_NE(RunSim("--lines 1 --out " + Path("x.pcd")).exit_code, 0);
  EXPECT_NE(RunSim("--require unicorn --out " + Path("x.pcd")).exit_code, 0);
  EXPECT_FALSE(std::filesystem::exists(Path("x.pcd")));
}

}  // namespace
}  // namespace silhouette::sim
