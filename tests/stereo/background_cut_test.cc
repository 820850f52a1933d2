#include "silhouette/stereo/depth/background_cut.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "silhouette/stereo/depth/scene_disparity.h"

namespace silhouette {
namespace {

constexpr int kWallDisparity = 20, kBoxDisparity = 60;

// A wall whose red paint varies in brightness in 4 px cells (shades of one colour, as a
// colour segmentation takes them all), kWallDisparity px further left in the right view,
// and in front of it a flat box of the same red, kBoxDisparity px further left.
struct Scene {
  cv::Mat left, right;
  cv::Mat left_box;  // CV_8UC1, 255 on the box in the left view
  cv::Mat region;    // the box and the wall around it, as the colours find them
};

Scene WallAndBox() {
  const cv::Size size(640, 480);
  cv::Mat cells(size.height / 4 + 1, size.width / 4 + kWallDisparity / 4 + 1, CV_32F);
  cv::RNG rng(3);
  rng.fill(cells, cv::RNG::UNIFORM, 0.6, 1.2);
  cv::Mat shade;
  cv::resize(cells, shade, cv::Size(cells.cols * 4, cells.rows * 4), 0, 0, cv::INTER_NEAREST);
  const cv::Vec3b red(30, 30, 200);
  const auto wall = [&](int x0) {
    cv::Mat3b w(size);
    for (int y = 0; y < size.height; ++y) {
      for (int x = 0; x < size.width; ++x) {
        const float g = shade.at<float>(y, x + x0);
        w(y, x) =
            cv::Vec3b(cv::saturate_cast<uchar>(red[0] * g), cv::saturate_cast<uchar>(red[1] * g),
                      cv::saturate_cast<uchar>(red[2] * g));
      }
    }
    return cv::Mat(w);
  };
  Scene s;
  s.left = wall(0);  // a wall point at x in the left is at x - d in the right
  s.right = wall(kWallDisparity);
  const cv::Rect box(300, 180, 90, 140);
  const cv::Scalar box_red(27, 27, 180);
  s.left_box = cv::Mat::zeros(size, CV_8UC1);
  s.left_box(box).setTo(255);
  s.left.setTo(box_red, s.left_box);
  s.right(box - cv::Point(kBoxDisparity, 0)).setTo(box_red);
  s.region = cv::Mat::zeros(size, CV_8UC1);
  s.region(cv::Rect(120, 60, 400, 300)).setTo(255);
  return s;
}

double IoU(const cv::Mat& a, const cv::Mat& b) {
  return static_cast<double>(cv::countNonZero(a & b)) / cv::countNonZero(a | b);
}

TEST(SceneDisparityTest, TheTexturedWallGetsItsDisparityAndTheRegionBoundsTheWork) {
  const Scene s = WallAndBox();
  Result<SceneDisparity> d = ComputeSceneDisparity(s.left, s.right);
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
  Result<SceneDisparity> part = ComputeSceneDisparity(s.left, s.right, {}, region);
  ASSERT_TRUE(part.ok()) << part.status().ToString();
  const cv::Rect inside(region.x / 2, region.y / 2, region.width / 2, region.height / 2);
  const cv::Mat same = cv::abs(part->disparity(inside) - d->disparity(inside)) < 0.5;
  EXPECT_GT(cv::countNonZero(same), 0.95 * inside.area());
  EXPECT_EQ(cv::countNonZero(part->disparity(cv::Rect(0, 0, 320, 30))), 0);
}

TEST(BackgroundCutTest, CutsTheWallOffTheBox) {
  const Scene s = WallAndBox();
  Result<SceneDisparity> d = ComputeSceneDisparity(s.left, s.right);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  Result<BackgroundCut> cut = CutBackground(s.region, *d, 2.0);
  ASSERT_TRUE(cut.ok()) << cut.status().ToString();
  EXPECT_GE(cut->planes, 1);
  EXPECT_GT(IoU(cut->mask, s.left_box), 0.9);
  // The cut is inside the region it was given.
  EXPECT_EQ(cv::countNonZero(cut->mask & ~s.region), 0);
}

TEST(BackgroundCutTest, ARegionWithoutABackgroundPlaneIsLeftAsItIs) {
  const Scene s = WallAndBox();
  Result<SceneDisparity> d = ComputeSceneDisparity(s.left, s.right);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  Result<BackgroundCut> cut = CutBackground(s.left_box, *d, 2.0);
  ASSERT_TRUE(cut.ok()) << cut.status().ToString();
  EXPECT_EQ(cut->planes, 0);
  EXPECT_EQ(cv::countNonZero(cut->mask != s.left_box), 0);
}

TEST(BackgroundCutTest, BadInputIsNamed) {
  const Scene s = WallAndBox();
  EXPECT_EQ(ComputeSceneDisparity(s.left, cv::Mat()).status().code(), StatusCode::kInvalidArgument);
  SceneDisparityParams even_block;
  even_block.block_px = 4;
  EXPECT_NE(ComputeSceneDisparity(s.left, s.right, even_block).status().message().find("block_px"),
            std::string::npos);
  Result<SceneDisparity> d = ComputeSceneDisparity(s.left, s.right);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  SceneDisparity cropped = *d;
  cropped.disparity = d->disparity(cv::Rect(0, 0, 100, 100));
  EXPECT_NE(CutBackground(s.region, cropped, 2.0).status().message().find("scene: need"),
            std::string::npos);
  EXPECT_EQ(CutBackground(cv::Mat(), *d, 2.0).status().code(), StatusCode::kInvalidArgument);
  BackgroundCutParams p;
  p.min_plane_fraction = 0;
  EXPECT_NE(CutBackground(s.region, *d, 2.0, p).status().message().find("min_plane_fraction"),
            std::string::npos);
}

}  // namespace
}  // namespace silhouette
