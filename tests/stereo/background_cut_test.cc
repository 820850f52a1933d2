#include "silhouette/stereo/depth/background_cut.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/imgcodecs.hpp>

#include "silhouette/stereo/depth/scene_disparity.h"

namespace silhouette {
namespace {

constexpr int kWallDisparity = 20, kBoxDisparity = 60;

// A wall whose red paint varies in brightness in 4 px cells (shades of one colour, as a
// colour segmentation takes them all), kWallDisparity px further left in the right view,
// and in front of it a flat box of the same red, kBoxDisparity px further left.
struct Scene {
  cv::Mat left, right;
  cv::Mat left_box, right_box;  // CV_8UC1, 255 on the box in each view
  cv::Mat region;               // the box and the wall around it, as the colours find them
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
        w(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(red[0] * g),
                            cv::saturate_cast<uchar>(red[1] * g),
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
  s.right_box = cv::Mat::zeros(size, CV_8UC1);
  s.left_box(box).setTo(255);
  s.right_box(box - cv::Point(kBoxDisparity, 0)).setTo(255);
  s.left.setTo(box_red, s.left_box);
  s.right.setTo(box_red, s.right_box);
  s.region = cv::Mat::zeros(size, CV_8UC1);
  s.region(cv::Rect(120, 60, 400, 300)).setTo(255);
  return s;
}

double IoU(const cv::Mat& a, const cv::Mat& b) {
  return static_cast<double>(cv::countNonZero(a & b)) / cv::countNonZero(a | b);
}

TEST(SceneDisparityTest, TheTexturedWallGetsItsDisparityInBothViews) {
  const Scene s = WallAndBox();
  Result<SceneDisparity> d = ComputeSceneDisparity(s.left, s.right);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  ASSERT_EQ(d->shrink, 2);
  ASSERT_EQ(d->left.size(), cv::Size(320, 240));
  // Away from the box, most of the wall within 1 px of its disparity (shrunk: 10).
  for (const cv::Mat* map : {&d->left, &d->right}) {
    const cv::Mat wall = (*map)(cv::Rect(20, 20, 100, 200));
    const cv::Mat right = cv::abs(wall - kWallDisparity / 2.0) < 1.0;
    EXPECT_GT(cv::countNonZero(right), 0.8 * wall.total());
  }
  // The box's inside has no texture; the wall has.
  EXPECT_LT(d->left_texture.at<float>(125, 172), 1.0f);
  EXPECT_GT(cv::mean(d->left_texture(cv::Rect(20, 20, 100, 200)))[0], 6.0);
}

TEST(BackgroundCutTest, CutsTheWallOffTheBoxInEachView) {
  const Scene s = WallAndBox();
  Result<SceneDisparity> d = ComputeSceneDisparity(s.left, s.right);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  Result<BackgroundCut> left = CutBackground(s.region, d->left, d->left_texture, d->shrink, 2.0);
  ASSERT_TRUE(left.ok()) << left.status().ToString();
  EXPECT_GE(left->planes, 1);
  EXPECT_GT(IoU(left->mask, s.left_box), 0.9);
  { cv::Mat v = s.left.clone(); v.setTo(cv::Scalar(0,255,0), left->mask); cv::Mat dv; d->left.convertTo(dv, CV_8U, 4); cv::imwrite("/tmp/lk/bc.png", v); cv::imwrite("/tmp/lk/bcd.png", dv);}
  Result<BackgroundCut> right =
      CutBackground(s.region, d->right, d->right_texture, d->shrink, 2.0);
  ASSERT_TRUE(right.ok()) << right.status().ToString();
  EXPECT_GT(IoU(right->mask, s.right_box), 0.9);
}

TEST(BackgroundCutTest, ARegionWithoutABackgroundPlaneIsLeftAsItIs) {
  const Scene s = WallAndBox();
  Result<SceneDisparity> d = ComputeSceneDisparity(s.left, s.right);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  Result<BackgroundCut> cut = CutBackground(s.left_box, d->left, d->left_texture, d->shrink, 2.0);
  ASSERT_TRUE(cut.ok()) << cut.status().ToString();
  EXPECT_EQ(cut->planes, 0);
  EXPECT_EQ(cv::countNonZero(cut->mask != s.left_box), 0);
}

TEST(BackgroundCutTest, BadInputIsNamed) {
  const Scene s = WallAndBox();
  EXPECT_EQ(ComputeSceneDisparity(s.left, cv::Mat()).status().code(),
            StatusCode::kInvalidArgument);
  SceneDisparityParams even_block;
  even_block.block_px = 4;
  EXPECT_NE(ComputeSceneDisparity(s.left, s.right, even_block).status().message().find("block_px"),
            std::string::npos);
  const cv::Mat map = cv::Mat::zeros(240, 320, CV_32F);
  EXPECT_NE(CutBackground(s.region, map(cv::Rect(0, 0, 100, 100)), map, 2, 2.0)
                .status()
                .message()
                .find("disparity, texture"),
            std::string::npos);
  EXPECT_EQ(CutBackground(cv::Mat(), map, map, 2, 2.0).status().code(),
            StatusCode::kInvalidArgument);
  BackgroundCutParams p;
  p.min_plane_fraction = 0;
  EXPECT_NE(CutBackground(s.region, map, map, 2, 2.0, p).status().message().find(
                "min_plane_fraction"),
            std::string::npos);
}

}  // namespace
}  // namespace silhouette
