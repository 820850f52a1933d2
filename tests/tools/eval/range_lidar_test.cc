// The range evaluation's lidar64 scans (MakeRangeScan with Sensor::kLidar64): 64 rows of
// 2048 firings, persons within the lidar's range all around the sensor, rooms and open
// outdoor spaces mixed by the documented share, the splits' meshes unchanged.
#include <gtest/gtest.h>

#include <algorithm>

#include "tests/tools/eval/mesh_catalog_fixture.h"
#include "tools/eval/range_dataset.h"

namespace silhouette::eval {
namespace {

using RangeLidarTest = MeshCatalogTest;

TEST(SensorNamesTest, ParseAndName) {
  EXPECT_EQ(ParseSensor("3dls"), Sensor::k3dls);
  EXPECT_EQ(ParseSensor("lidar64"), Sensor::kLidar64);
  EXPECT_FALSE(ParseSensor("hdl64").has_value());
  EXPECT_STREQ(SensorName(Sensor::kLidar64), "lidar64");
  EXPECT_EQ(ParseSensor("depthcam"), Sensor::kDepthCamera);
  EXPECT_STREQ(SensorName(Sensor::kDepthCamera), "depthcam");
}

// The depth camera's scans: 640 x 480 frames from 1 m up, the person within the
// camera's ranges and in its field of view.
TEST_F(RangeLidarTest, DepthCameraScansAreFramesWithThePersonInView) {
  RangeSceneOptions options;
  options.sensor = Sensor::kDepthCamera;
  ASSERT_TRUE(options.Validate().ok());
  for (int i = 0; i < 3; ++i) {
    Result<RangeScan> scan = MakeRangeScan(catalog_, options, true, i, 1);
    ASSERT_TRUE(scan.ok()) << scan.status().ToString();
    EXPECT_EQ(scan->scan.scan.width, 640);
    EXPECT_EQ(scan->scan.scan.height, 480);
    EXPECT_NEAR(scan->scan.scan.pose.position.z(), options.depth_camera.mount_height_m, 0.05);
    int person = 0;
    for (uint8_t m : scan->marked) person += m != 0;
    EXPECT_GT(person, 1000) << i;
    EXPECT_GE(scan->person_range_m, options.depth_camera.min_range_m - 0.5);
    EXPECT_LE(scan->person_range_m, options.depth_camera.max_range_m + 0.5);
  }
  options.depth_camera.max_range_m = options.depth_camera.min_range_m;
  EXPECT_NE(options.Validate().message().find("depth_camera.max_range_m"), std::string::npos);
}

TEST_F(RangeLidarTest, ScansAreRingsWithPersonsAllAroundInRoomsAndOutdoors) {
  RangeSceneOptions options;
  options.sensor = Sensor::kLidar64;
  options.split = EvalSplit::kDev;
  const std::vector<std::string>& persons = PersonModels(MeshRole::kDevTest);
  int outdoor = 0, behind = 0, far = 0;
  const int n = 10;
  for (int i = 0; i < n; ++i) {
    Result<RangeScan> scan = MakeRangeScan(catalog_, options, false, i, 1);
    ASSERT_TRUE(scan.ok()) << scan.status().ToString();
    const Scan& s = scan->scan.scan;
    EXPECT_EQ(s.height, 64);
    EXPECT_EQ(s.width, 2048);
    EXPECT_NE(std::find(persons.begin(), persons.end(), scan->person_model), persons.end());
    EXPECT_GE(scan->person_range_m, options.lidar.min_range_m);
    EXPECT_LE(scan->person_range_m, options.lidar.max_range_m);
    // The sensor's height above the flat floor (paper protocol: the pose is given).
    EXPECT_NEAR(s.pose.position.z(), options.lidar.mount_height_m, 1e-9);
    int person_cells = 0, walls = 0, ceilings = 0;
    double mean_x = 0;
    for (int c = 0; c < s.size(); ++c) {
      person_cells += scan->marked[c];
      if (scan->marked[c]) mean_x += s.points[c].x();
      walls += scan->scan.kind[c] == SurfaceKind::kWall;
      ceilings += scan->scan.kind[c] == SurfaceKind::kCeiling;
    }
    EXPECT_GT(person_cells, 20) << "scan " << i;
    behind += person_cells > 0 && mean_x / person_cells < 0;
    far += scan->person_range_m > 6.0;
    if (scan->outdoor) {
      ++outdoor;
      EXPECT_EQ(walls, 0) << "scan " << i;
      EXPECT_EQ(ceilings, 0) << "scan " << i;
    } else {
      EXPECT_GT(walls, 0) << "scan " << i;
      EXPECT_LE(scan->person_range_m, 7.5) << "a room holds it";
    }
  }
  // Half the scans outdoors (per-scan draws: 10 scans give 2..8 with 98 % probability;
  // these seeds are fixed, so this is a check on the draw, not a flaky bound).
  EXPECT_GE(outdoor, 2);
  EXPECT_LE(outdoor, 8);
  EXPECT_GE(behind, 1) << "persons stand all around, not only ahead";
  EXPECT_GE(far, 1) << "outdoor persons reach beyond a room's range";
}

TEST_F(RangeLidarTest, OutdoorShareZeroAndOneGiveOnlyRoomsOrOnlyOutdoors) {
  RangeSceneOptions options;
  options.sensor = Sensor::kLidar64;
  for (double share : {0.0, 1.0}) {
    options.lidar.outdoor_share = share;
    for (int i = 0; i < 2; ++i) {
      Result<RangeScan> scan = MakeRangeScan(catalog_, options, true, i, 1);
      ASSERT_TRUE(scan.ok()) << scan.status().ToString();
      EXPECT_EQ(scan->outdoor, share == 1.0);
    }
  }
  options.lidar.outdoor_share = 1.5;
  EXPECT_EQ(options.Validate().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace silhouette::eval
