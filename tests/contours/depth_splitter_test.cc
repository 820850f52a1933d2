#include "silhouette/contours/depth_splitter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "silhouette/contours/contour_extractor.h"

namespace silhouette {
namespace {

constexpr double kRadPerPx = 0.25 * std::numbers::pi / 180.0;  // 4 px per degree

// A range image of constant range `wall_m` (a surface facing the sensor), rows x cols,
// centred on the horizon.
RangeImage Facing(int rows, int cols, float wall_m) {
  RangeImage image;
  image.range_m = cv::Mat1f(rows, cols, wall_m);
  image.projection.rad_per_px = kRadPerPx;
  image.projection.elevation_max_rad = rows / 2 * kRadPerPx;
  image.projection.azimuth_max_rad = cols / 2 * kRadPerPx;
  image.projection.width = cols;
  image.projection.height = rows;
  return image;
}

RegionParts SplitOk(const DepthSplitter& splitter, const RangeImage& image,
                    const cv::Mat1b& binary) {
  Result<RegionParts> parts = splitter.Split(image, binary);
  EXPECT_TRUE(parts.ok()) << parts.status().ToString();
  return parts.ok() ? *parts : RegionParts{};
}

DepthSplitter::Params Disabled() {
  DepthSplitter::Params p;
  p.enabled = false;
  return p;
}

// The split is off by default; these tests switch it on.
DepthSplitter::Params On() {
  DepthSplitter::Params p;
  p.enabled = true;
  return p;
}

// A box whose front is 0.2 m before the wall at 3 m it stands against: one binarised
// region (the adaptive threshold does not see a 0.2 m step), two objects.
TEST(DepthSplitterTest, SeparatesABoxFromTheWallItTouches) {
  RangeImage image = Facing(120, 200, 3.2f);
  const cv::Rect box(60, 30, 50, 90);  // down to the bottom row, as if standing
  image.range_m(box).setTo(3.0f);
  const cv::Mat1b binary(image.range_m.size(), uint8_t{255});

  const RegionParts merged = SplitOk(DepthSplitter(Disabled()), image, binary);
  EXPECT_EQ(merged.count, 1);

  const RegionParts parts = SplitOk(DepthSplitter(On()), image, binary);
  ASSERT_EQ(parts.count, 2);
  const int box_label = parts.label(box.y + 10, box.x + 10);
  const int wall_label = parts.label(5, 5);
  EXPECT_NE(box_label, wall_label);
  EXPECT_EQ(cv::countNonZero(parts.label == box_label), box.area());
  EXPECT_EQ(cv::countNonZero(parts.label == wall_label),
            static_cast<int>(binary.total()) - box.area());

  // The contour extractor keeps them apart although they touch in the image.
  ContourExtractor::Params sizes;
  sizes.min_area_px = 100;
  const ContourExtractor extractor(sizes);
  Result<std::vector<Contour>> one = extractor.Extract(binary);
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one->size(), 1u);
  Result<std::vector<Contour>> two = extractor.ExtractParts(parts);
  ASSERT_TRUE(two.ok()) << two.status().ToString();
  ASSERT_EQ(two->size(), 2u);
  EXPECT_EQ((*two)[1].bbox, box);  // the smaller one
}

// The criterion is the angle, not the step: the same 0.2 m is a break at 3 m, while a
// 0.05 m step at 3 m (beta ~15 deg at 0.25 deg per pixel) is one surface.
TEST(DepthSplitterTest, CutsStepsByTheirAngleNotTheirDepth) {
  RangeImage image = Facing(60, 100, 3.05f);
  image.range_m(cv::Rect(0, 0, 50, 60)).setTo(3.0f);
  const cv::Mat1b binary(image.range_m.size(), uint8_t{255});
  EXPECT_EQ(SplitOk(DepthSplitter(On()), image, binary).count, 1);
  // The beta of a 0.05 m step at 3 m is ~14.6 deg: a 20 deg threshold cuts it.
  DepthSplitter::Params strict = On();
  strict.min_angle = Degrees(20);
  EXPECT_EQ(SplitOk(DepthSplitter(strict), image, binary).count, 2);
}

// A surface tilted away smoothly (range rising 2 cm per pixel from 2 m to 4 m: beta
// 24-41 deg) is one object, however far its ends lie apart.
TEST(DepthSplitterTest, KeepsASmoothDepthGradientWhole) {
  RangeImage image = Facing(80, 101, 0.0f);
  for (int c = 0; c < image.range_m.cols; ++c) {
    image.range_m.col(c).setTo(static_cast<float>(2.0 + 0.02 * c));
  }
  const cv::Mat1b binary(image.range_m.size(), uint8_t{255});
  const RegionParts parts = SplitOk(DepthSplitter(On()), image, binary);
  EXPECT_EQ(parts.count, 1);
  EXPECT_EQ(cv::countNonZero(parts.label == 1), static_cast<int>(binary.total()));
}

// A fine image (0.05 deg per pixel: 1 mm apart at 1.2 m) of a surface facing the sensor
// whose range jumps by 8 mm, as a depth camera's quantised range does: beta of each step
// is ~7.5 deg, a cut by the paper's rule alone, noise that min_step_m keeps whole.
TEST(DepthSplitterTest, StepsBelowMinStepNeverCut) {
  RangeImage image = Facing(60, 100, 1.2f);
  image.projection.rad_per_px = 0.05 * std::numbers::pi / 180.0;
  for (int c = 0; c < 100; c += 8) image.range_m.colRange(c, c + 4).setTo(1.208f);
  const cv::Mat1b binary(image.range_m.size(), uint8_t{255});
  EXPECT_EQ(SplitOk(DepthSplitter(On()), image, binary).count, 1);
  DepthSplitter::Params papers = On();
  papers.min_step_m = 0;
  EXPECT_GT(SplitOk(DepthSplitter(papers), image, binary).count, 1);
}

// A thin object whose pixels touch only at corners (a leg seen through dropouts) is one
// part, as it is one region to the contour follower.
TEST(DepthSplitterTest, DiagonalNeighboursAreOnePart) {
  const RangeImage image = Facing(40, 40, 3.0f);
  cv::Mat1b binary = cv::Mat1b::zeros(40, 40);
  for (int i = 5; i < 35; ++i) binary(i, i) = 255;
  const RegionParts parts = SplitOk(DepthSplitter(On()), image, binary);
  EXPECT_EQ(parts.count, 1);
}

// Separate binarised regions stay separate parts even at the same range.
TEST(DepthSplitterTest, KeepsRegionsOfTheBinaryImageApart) {
  const RangeImage image = Facing(50, 100, 3.0f);
  cv::Mat1b binary = cv::Mat1b::zeros(50, 100);
  binary(cv::Rect(5, 5, 30, 40)).setTo(255);
  binary(cv::Rect(40, 5, 30, 40)).setTo(255);
  const RegionParts parts = SplitOk(DepthSplitter(On()), image, binary);
  EXPECT_EQ(parts.count, 2);
  EXPECT_EQ(cv::countNonZero(parts.label != 0), 2 * 30 * 40);
}

TEST(DepthSplitterTest, PixelsWithoutAValidRangeBelongToNoPart) {
  RangeImage image = Facing(40, 60, 3.0f);
  image.range_m(10, 10) = 0.0f;
  image.range_m(20, 30) = std::numeric_limits<float>::quiet_NaN();
  image.range_m(25, 40) = std::numeric_limits<float>::infinity();
  image.range_m(30, 50) = -1.0f;
  // A column of missing ranges cuts the region in two.
  image.range_m.col(45).setTo(0.0f);
  const cv::Mat1b binary(image.range_m.size(), uint8_t{255});
  const RegionParts parts = SplitOk(DepthSplitter(On()), image, binary);
  EXPECT_EQ(parts.count, 2);
  EXPECT_EQ(parts.label(10, 10), 0);
  EXPECT_EQ(parts.label(20, 30), 0);
  EXPECT_EQ(parts.label(25, 40), 0);
  EXPECT_EQ(parts.label(30, 50), 0);
  EXPECT_EQ(cv::countNonZero(parts.label.col(45)), 0);
  EXPECT_EQ(cv::countNonZero(parts.label != 0), 40 * 60 - 40 - 4);
}

TEST(DepthSplitterTest, RejectsBadInput) {
  const RangeImage image = Facing(20, 30, 3.0f);
  const cv::Mat1b binary(20, 30, uint8_t{255});
  const DepthSplitter splitter({});
  EXPECT_EQ(splitter.Split(image, cv::Mat1b()).status().code(), StatusCode::kInvalidArgument);
  Result<RegionParts> wrong_size = splitter.Split(image, cv::Mat1b(20, 31, uint8_t{255}));
  EXPECT_EQ(wrong_size.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(wrong_size.status().message().find("range_m"), std::string::npos);
  RangeImage no_projection = image;
  no_projection.projection.rad_per_px = 0;
  EXPECT_EQ(splitter.Split(no_projection, binary).status().code(), StatusCode::kInvalidArgument);
  for (const double deg : {0.0, 90.0, -5.0, std::numeric_limits<double>::quiet_NaN()}) {
    DepthSplitter::Params p = On();
    p.min_angle = Degrees(deg);
    Result<RegionParts> bad = DepthSplitter(p).Split(image, binary);
    EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument) << deg;
    EXPECT_NE(bad.status().message().find("min_angle"), std::string::npos);
  }
  DepthSplitter::Params negative_step = On();
  negative_step.min_step_m = -0.01;
  Result<RegionParts> bad = DepthSplitter(negative_step).Split(image, binary);
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("min_step_m"), std::string::npos);
  DepthSplitter::Params bad_threshold = On();
  bad_threshold.enable_from_pixels_per_degree = -1;
  Result<RegionParts> bad_auto = DepthSplitter(bad_threshold).Split(image, binary);
  EXPECT_EQ(bad_auto.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad_auto.status().message().find("enable_from_pixels_per_degree"), std::string::npos);
}

TEST(DepthSplitterTest, EnabledAtTheConfiguredResolutionOrAbove) {
  DepthSplitter::Params p;
  ASSERT_FALSE(p.enabled);
  EXPECT_FALSE(p.EnabledAt(4.0));
  EXPECT_TRUE(p.EnabledAt(p.enable_from_pixels_per_degree));
  EXPECT_TRUE(p.EnabledAt(10.0));
  p.enable_from_pixels_per_degree = 0;
  EXPECT_FALSE(p.EnabledAt(20.0));
  p.enabled = true;
  EXPECT_TRUE(p.EnabledAt(1.0));
}

TEST(ContourExtractorPartsTest, DropsSmallPartsAndRejectsBadLabels) {
  RegionParts parts;
  parts.label = cv::Mat1i::zeros(60, 80);
  parts.label(cv::Rect(5, 5, 40, 40)).setTo(1);
  parts.label(cv::Rect(45, 5, 5, 5)).setTo(2);  // touches part 1, below min_area_px
  parts.count = 2;
  ContourExtractor::Params sizes;
  sizes.min_area_px = 100;
  Result<std::vector<Contour>> contours = ContourExtractor(sizes).ExtractParts(parts);
  ASSERT_TRUE(contours.ok()) << contours.status().ToString();
  ASSERT_EQ(contours->size(), 1u);
  EXPECT_EQ((*contours)[0].bbox, cv::Rect(5, 5, 40, 40));
  parts.label(0, 0) = 3;
  EXPECT_EQ(ContourExtractor(sizes).ExtractParts(parts).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ContourExtractor(sizes).ExtractParts(RegionParts{}).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace silhouette
