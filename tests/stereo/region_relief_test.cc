#include "silhouette/stereo/depth/region_relief.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "tests/testing/stereo_fixtures.h"

namespace silhouette {
namespace {

using testing::DrawnStereoScene;
using testing::kDrawnRed;
using testing::SquareOutline;
using testing::TexturedWallScene;

// The scene's disparities where MeasureRegionRelief reads them for its mask.
SceneDisparity DisparityFor(const DrawnStereoScene& s) {
  Result<SceneDisparity> d =
      ComputeSceneDisparity(s.pair.left, s.pair.right, 2.0, {},
                            ReliefBox(s.mask, SceneDisparityParams().shrink, RegionReliefParams()));
  EXPECT_TRUE(d.ok()) << d.status().ToString();
  return d.ok() ? *d : SceneDisparity();
}

Result<RegionRelief> ReliefOf(const DrawnStereoScene& s) {
  return MeasureRegionRelief(s.mask, DisparityFor(s));
}

TEST(RegionReliefTest, ABoxBeforeATexturedWallStandsOut) {
  // 0.3 m at 1.2 m before a wall at 2.4 m: a 26 px step (13 at the map's half size).
  const DrawnStereoScene s = TexturedWallScene(SquareOutline(0.3), 1.2, 2.4, kDrawnRed, 1);
  Result<RegionRelief> r = ReliefOf(s);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_GE(r->points, 40);
  // Three times the threshold. Not all: left of the box the wall is hidden from the right
  // camera, and a horizontal edge holds no texture the matcher can use.
  EXPECT_GT(r->step_fraction, 0.3);
  EXPECT_FALSE(r->flat);
}

TEST(RegionReliefTest, APosterOnTheWallLiesFlat) {
  // The same square painted on the wall, in the wall's texture.
  const DrawnStereoScene s = TexturedWallScene(SquareOutline(0.3), 2.4, 2.4, kDrawnRed, 1);
  Result<RegionRelief> r = ReliefOf(s);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_GE(r->points, 40);
  EXPECT_LT(r->step_fraction, 0.05);
  EXPECT_TRUE(r->flat);
}

TEST(RegionReliefTest, FarAwayAPosterIsUndecided) {
  // 1 m at 8 m: 8 px of disparity (4 at half size), where an object a fifth of its
  // distance before the wall would make a step below the 1 px the relief can see.
  const DrawnStereoScene s = TexturedWallScene(SquareOutline(1.0), 8, 8, kDrawnRed, 1);
  Result<RegionRelief> r = ReliefOf(s);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_GE(r->points, 40);
  EXPECT_LT(r->step_fraction, 0.05);
  EXPECT_NEAR(r->median_disparity_px, 4, 0.5);
  EXPECT_FALSE(r->flat);
}

TEST(RegionReliefTest, WithoutTextureAroundItNothingIsDecided) {
  // An untextured background: no trusted disparity outside the object.
  DrawnStereoScene s = testing::DrawStereoScene(SquareOutline(0.3), 1.2, kDrawnRed, 1);
  const cv::Rect box = cv::boundingRect(s.mask);
  const int d = cvRound(testing::kRigFx * testing::kRigBaselineM / 1.2);
  s.pair.left.setTo(cv::Scalar(150, 150, 150));
  s.pair.right.setTo(cv::Scalar(150, 150, 150));
  s.pair.left(box).setTo(kDrawnRed);
  s.pair.right(box - cv::Point(d, 0)).setTo(kDrawnRed);
  Result<RegionRelief> r = ReliefOf(s);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_LT(r->points, RegionReliefParams().min_points);
  EXPECT_EQ(r->step_fraction, -1);
  EXPECT_FALSE(r->flat);
}

TEST(RegionReliefTest, BadInputIsRefusedByName) {
  const DrawnStereoScene s = TexturedWallScene(SquareOutline(0.3), 1.2, 2.4, kDrawnRed, 1);
  const SceneDisparity d = DisparityFor(s);
  SceneDisparity cropped = d;
  cropped.disparity = d.disparity(cv::Rect(0, 0, 100, 100));
  EXPECT_NE(MeasureRegionRelief(s.mask, cropped).status().message().find("scene: need"),
            std::string::npos);
  EXPECT_EQ(MeasureRegionRelief(cv::Mat(), d).status().code(), StatusCode::kInvalidArgument);
  RegionReliefParams p;
  p.min_step_fraction = 2;
  EXPECT_NE(MeasureRegionRelief(s.mask, d, p).status().message().find("min_step_fraction"),
            std::string::npos);
}

}  // namespace
}  // namespace silhouette
