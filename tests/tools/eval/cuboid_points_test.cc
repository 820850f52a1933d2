#include "tools/eval/cuboid_points.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>

#include "silhouette/scan/readers/scan_reader.h"
#include "tests/scan/scan_test_util.h"

namespace silhouette::eval {
namespace {

using testing_util::TempDir;
using testing_util::WriteBytes;

TEST(CuboidPointsTest, YawedBoxKeepsPointsInItsOwnAxes) {
  Cuboid box;
  box.centre_m = {10, 5, 1};
  box.size_lwh_m = {2.0, 0.5, 1.8};
  box.yaw_rad = std::numbers::pi / 2;  // length along the world's y
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Eigen::Vector3f> points = {
      {10, 5, 1},           // centre
      {10, 5.9f, 1},        // 0.9 along the length (world y): inside
      {10.9f, 5, 1},        // 0.9 across (world x), half width 0.25: outside
      {10.2f, 4.1f, 0.2f},  // 0.2 across, 0.9 along, 0.8 down: inside
      {10, 5, 1.95f},       // above the top (1 + 0.9)
      {10, 6, 1.9f},        // on the corner: boundary included
      {nan, 5, 1},
  };
  EXPECT_EQ(PointsInCuboid(points, box), (std::vector<int>{0, 1, 3, 5}));
}

TEST(CuboidPointsTest, MalformedJsonNamesFileAndEntry) {
  TempDir dir;
  EXPECT_EQ(ReadSweepCuboids(dir.File("none.json")).status().code(), StatusCode::kNotFound);
  const std::string good =
      R"({"category": "PEDESTRIAN", "track_uuid": "a", "center_xyz_m": [1, 2, 3],)"
      R"( "size_lwh_m": [0.6, 0.7, 1.7], "yaw_rad": 0.5})";
  struct Case {
    std::string text, want;
  } cases[] = {
      {"{", "not valid json"},
      {R"({"cuboids": 3})", "no \"cuboids\" array"},
      {R"({"cuboids": [)" + good + R"(, {"category": "CAR"}]})", "cuboids[1].track_uuid"},
      {R"({"cuboids": [{"category": "X", "track_uuid": "b", "center_xyz_m": [1, 2],)"
       R"( "size_lwh_m": [1, 1, 1], "yaw_rad": 0}]})",
       "cuboids[0].center_xyz_m: expected an array of 3 numbers"},
      {R"({"cuboids": [{"category": "X", "track_uuid": "b", "center_xyz_m": [1, 2, 3],)"
       R"( "size_lwh_m": [1, -1, 1], "yaw_rad": 0}]})",
       "cuboids[0].size_lwh_m: negative size"},
  };
  for (const Case& c : cases) {
    const std::string path = dir.File("bad.json");
    WriteBytes(path, c.text);
    Result<std::vector<Cuboid>> r = ReadSweepCuboids(path);
    ASSERT_FALSE(r.ok()) << c.text;
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(r.status().message().find(path), std::string::npos) << r.status().message();
    EXPECT_NE(r.status().message().find(c.want), std::string::npos) << r.status().message();
  }
  WriteBytes(dir.File("good.json"), R"({"cuboids": [)" + good + "]}");
  Result<std::vector<Cuboid>> r = ReadSweepCuboids(dir.File("good.json"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->size(), 1u);
  EXPECT_EQ((*r)[0].category, "PEDESTRIAN");
  EXPECT_EQ((*r)[0].size_lwh_m, Eigen::Vector3d(0.6, 0.7, 1.7));
}

// The real Argoverse 2 sweeps: every box's point count is the one the json was
// written with (num_interior_pts, counted by the same rule from the same points).
// Skipped when the data is absent; a failure when it is present but does not load.
class ArgoverseCuboidTest : public ::testing::TestWithParam<const char*> {};

TEST_P(ArgoverseCuboidTest, PointCountsMatchTheAnnotations) {
  const std::string stem =
      std::string(SILHOUETTE_SHARED_DATA) + "/lidar_argoverse2_sample/" + GetParam();
  if (!std::filesystem::exists(stem + ".json")) GTEST_SKIP() << stem << ".json absent";
  Result<std::vector<Eigen::Vector3f>> points = ReadKittiBinPoints(stem + ".bin");
  ASSERT_TRUE(points.ok()) << points.status().ToString();
  Result<std::vector<Cuboid>> cuboids = ReadSweepCuboids(stem + ".json");
  ASSERT_TRUE(cuboids.ok()) << cuboids.status().ToString();
  std::ifstream in(stem + ".json");
  const nlohmann::json doc = nlohmann::json::parse(in);
  const auto& listed = doc.at("cuboids");
  ASSERT_EQ(cuboids->size(), listed.size());
  EXPECT_EQ(cuboids->size(), 81u);  // PROVENANCE.md
  for (size_t i = 0; i < cuboids->size(); ++i) {
    EXPECT_EQ(static_cast<int>(PointsInCuboid(*points, (*cuboids)[i]).size()),
              listed[i].at("num_interior_pts").get<int>())
        << (*cuboids)[i].category << " " << i;
  }
  const std::vector<LabelledObject> pedestrians = ObjectsOfCategory(*points, *cuboids);
  EXPECT_EQ(pedestrians.size(), 15u);
  int with_points = 0;
  for (const LabelledObject& p : pedestrians) with_points += !p.points.empty();
  std::printf("[ figures ] %s: %zu pedestrians, %d with points\n", GetParam(), pedestrians.size(),
              with_points);
}

INSTANTIATE_TEST_SUITE_P(BothSweeps, ArgoverseCuboidTest,
                         ::testing::Values("315966265259836000", "315966265360032000"));

}  // namespace
}  // namespace silhouette::eval
