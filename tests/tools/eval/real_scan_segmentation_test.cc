#include "tools/eval/real_scan_segmentation.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "silhouette/scan/readers/scan_reader.h"
#include "silhouette/synth/demo_scenes.h"

namespace silhouette::eval {
namespace {

TEST(RealScanSegmentationTest, GeneratedRoomHasFloorContoursAndThreePanels) {
  const DemoScene scene = MakeDemoScene(2, 7);
  SyntheticScanner::Params p;
  p.points_per_line = 181;
  p.lines = 250;
  Result<SyntheticScan> scan = SyntheticScanner(p).Capture(scene.scene, scene.scanner_pose, 7);
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  const std::string path =
      (std::filesystem::temp_directory_path() / "real_scan_segmentation_test.pcd").string();
  ASSERT_TRUE(WritePcdBinary(scan->scan, path).ok());

  Result<RealScanSegmentation> r = SegmentRealScan(path, Segmenter::Params{});
  std::filesystem::remove(path);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->name, "real_scan_segmentation_test.pcd");
  EXPECT_EQ(r->width, 181);
  EXPECT_EQ(r->height, 250);
  EXPECT_EQ(r->valid_points, scan->scan.CountValid());
  // Ground truth: the labeller's floor count is close to the true floor count.
  int true_floor = 0;
  for (SurfaceKind k : scan->kind) true_floor += k == SurfaceKind::kFloor;
  EXPECT_NEAR(r->floor_points, true_floor, 0.05 * true_floor);
  EXPECT_EQ(r->floor_points + r->ceiling_points + r->wall_points + r->object_points,
            r->valid_points);
  // Known figures of this seeded scene (MakeDemoScene(2, 7), seed 7): the labels' counts,
  // the image and the contours (the person and the box among them).
  EXPECT_EQ(r->floor_points, 21189);
  EXPECT_EQ(r->ceiling_points, 14166);
  EXPECT_EQ(r->wall_points, 8800);
  EXPECT_EQ(r->image_size, cv::Size(726, 486));
  EXPECT_EQ(r->contours, 6);
  EXPECT_EQ(r->picture.cols, r->image_size.width);
  EXPECT_GT(r->picture.rows, 3 * r->image_size.height);  // label grid + three image panels
  EXPECT_GT(r->times.Get(kStageRendering), 0.0);
  const std::string table = SegmentationTable({*r});
  EXPECT_NE(table.find("| real_scan_segmentation_test.pcd | 181 x 250 |"), std::string::npos)
      << table;
}

TEST(RealScanSegmentationTest, RealThreeDtkScanAndErrorsNameTheFile) {
  const std::string real =
      std::string(SILHOUETTE_SHARED_DATA) + "/lidar_3dtk_example_scans/scan000.3d";
  if (std::filesystem::exists(real)) {
    Result<RealScanSegmentation> r = SegmentRealScan(real, Segmenter::Params{});
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    // Known figures (also the row of `silhouette-eval segment` on it).
    EXPECT_EQ(r->valid_points, 79879);
    EXPECT_EQ(r->floor_points, 20631);
    EXPECT_EQ(r->ceiling_points, 6699);
    EXPECT_EQ(r->wall_points, 22493);
    EXPECT_EQ(r->image_size, cv::Size(725, 469));
    EXPECT_EQ(r->contours, 21);
  }
  Result<RealScanSegmentation> missing = SegmentRealScan("/nonexistent/x.pcd", {});
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().message().rfind("x.pcd: ", 0), 0u) << missing.status().message();
  EXPECT_FALSE(SegmentRealScan("/tmp/scan.xyz", {}).ok());
}

}  // namespace
}  // namespace silhouette::eval
