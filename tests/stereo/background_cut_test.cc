#include "silhouette/stereo/depth/background_cut.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "silhouette/stereo/depth/disparity_planes.h"
#include "silhouette/stereo/depth/scene_disparity.h"
#include "tests/testing/stereo_fixtures.h"

namespace silhouette {
namespace {

using testing::kBoxDisparity;
using testing::kWallDisparity;
using testing::WallAndBox;
using testing::WallScene;

TEST(SceneDisparityTest, TheTexturedWallGetsItsDisparityAndTheRegionBoundsTheWork) {
  const WallScene s = WallAndBox();
  Result<SceneDisparity> d = ComputeSceneDisparity(s.left, s.right, 2.0);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  ASSERT_EQ(d->shrink, 2);
  ASSERT_EQ(d->disparity.size(), cv::Size(320, 240));
  // Away from the box (and from the left border), most of the wall within 1 px of its
  // disparity (shrunk: 10).
  const cv::Mat wall = d->disparity(cv::Rect(20, 20, 100, 200));
  EXPECT_GT(cv::countNonZero(cv::abs(wall - kWallDisparity / 2.0) < 1.0), 0.8 * wall.total());
  // The box's inside has no texture; the wall has.
  EXPECT_LT(d->texture.at<float>(125, 172), 1.0f);
  EXPECT_GT(cv::mean(d->texture(cv::Rect(20, 20, 100, 200)))[0], 6.0);

  // Only a region: the same disparities inside it, none outside.
  const cv::Rect region(100, 100, 200, 100);
  Result<SceneDisparity> part = ComputeSceneDisparity(s.left, s.right, 2.0, {}, region);
  ASSERT_TRUE(part.ok()) << part.status().ToString();
  const cv::Rect inside(region.x / 2, region.y / 2, region.width / 2, region.height / 2);
  const cv::Mat same = cv::abs(part->disparity(inside) - d->disparity(inside)) < 0.5;
  EXPECT_GT(cv::countNonZero(same), 0.95 * inside.area());
  EXPECT_EQ(cv::countNonZero(part->disparity(cv::Rect(0, 0, 320, 30))), 0);
}

TEST(BackgroundCutTest, CutsTheWallOffTheBox) {
  const WallScene s = WallAndBox();
  Result<SceneDisparity> d = ComputeSceneDisparity(s.left, s.right, 2.0);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  Result<BackgroundCut> cut = CutBackground(s.region, *d);
  ASSERT_TRUE(cut.ok()) << cut.status().ToString();
  EXPECT_GE(cut->planes, 1);
  EXPECT_GT(testing::MaskIoU(cut->mask, s.left_box), 0.9);
  // The cut is inside the region it was given.
  EXPECT_EQ(cv::countNonZero(cut->mask & ~s.region), 0);
}

TEST(BackgroundCutTest, ARegionWithoutABackgroundPlaneIsLeftAsItIs) {
  const WallScene s = WallAndBox();
  Result<SceneDisparity> d = ComputeSceneDisparity(s.left, s.right, 2.0);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  Result<BackgroundCut> cut = CutBackground(s.left_box, *d);
  ASSERT_TRUE(cut.ok()) << cut.status().ToString();
  EXPECT_EQ(cut->planes, 0);
  EXPECT_EQ(cv::countNonZero(cut->mask != s.left_box), 0);
}

// A hand-made scene map over a region: every pixel at the wall's disparity, the given
// share of them textured (trusted), spread evenly.
SceneDisparity WallMap(double textured_share) {
  SceneDisparity d;
  d.disparity = cv::Mat(120, 160, CV_32F, cv::Scalar(kWallDisparity));
  d.texture = cv::Mat::zeros(120, 160, CV_32F);
  d.min_texture = 6;
  const int every = static_cast<int>(std::lround(1 / textured_share));
  for (int i = 0; i < d.texture.rows * d.texture.cols; i += every) {
    d.texture.at<float>(i / d.texture.cols, i % d.texture.cols) = 10;
  }
  return d;
}

// A dark wall is textured in few of its pixels: a plane through all of them is a surface
// even though it explains less than min_plane_fraction of the region. An untextured
// object's few trusted pixels (its edges) make no surface.
TEST(DisparityPlanesTest, APlaneThroughMostTexturedPixelsOfAFewIsASurface) {
  const cv::Mat where(120, 160, CV_8UC1, cv::Scalar(255));
  DisparityPlaneParams params;
  ASSERT_GT(params.min_textured_share, 0);
  ASSERT_LT(0.15, params.min_plane_fraction);
  const std::vector<DisparityPlane> dark_wall = FitDisparityPlanes(WallMap(0.15), where, params);
  ASSERT_EQ(dark_wall.size(), 1u);
  EXPECT_NEAR(dark_wall[0].At(80, 60), kWallDisparity, 0.1);

  DisparityPlaneParams all_pixels = params;
  all_pixels.min_textured_share = 0;
  EXPECT_TRUE(FitDisparityPlanes(WallMap(0.15), where, all_pixels).empty());
  // Below min_textured_share: the trusted pixels could be an object's own edges.
  EXPECT_TRUE(FitDisparityPlanes(WallMap(0.05), where, params).empty());

  DisparityPlaneParams bad = params;
  bad.min_textured_plane_fraction = 0;
  EXPECT_NE(bad.Validate().message().find("min_textured_plane_fraction"), std::string::npos);
  bad = params;
  bad.min_textured_share = 1.5;
  EXPECT_NE(bad.Validate().message().find("min_textured_share"), std::string::npos);
}

TEST(BackgroundCutTest, BadInputIsNamed) {
  const WallScene s = WallAndBox();
  EXPECT_EQ(ComputeSceneDisparity(s.left, cv::Mat(), 2.0).status().code(),
            StatusCode::kInvalidArgument);
  SceneDisparityParams even_block;
  even_block.block_px = 4;
  EXPECT_NE(
      ComputeSceneDisparity(s.left, s.right, 2.0, even_block).status().message().find("block_px"),
      std::string::npos);
  Result<SceneDisparity> d = ComputeSceneDisparity(s.left, s.right, 2.0);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  SceneDisparity cropped = *d;
  cropped.disparity = d->disparity(cv::Rect(0, 0, 100, 100));
  EXPECT_NE(CutBackground(s.region, cropped).status().message().find("scene: need"),
            std::string::npos);
  EXPECT_EQ(CutBackground(cv::Mat(), *d).status().code(), StatusCode::kInvalidArgument);
  BackgroundCutParams p;
  p.planes.min_plane_fraction = 0;
  EXPECT_NE(CutBackground(s.region, *d, p).status().message().find("min_plane_fraction"),
            std::string::npos);
}

}  // namespace
}  // namespace silhouette
