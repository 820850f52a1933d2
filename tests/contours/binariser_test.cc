#include "silhouette/contours/binariser.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace silhouette {
namespace {

RangeImage WithGray(const cv::Mat1b& gray) {
  RangeImage image;
  image.gray = gray;
  return image;
}

cv::Mat1b ThresholdOk(const Binariser& b, const cv::Mat1b& gray) {
  Result<cv::Mat1b> out = b.Threshold(WithGray(gray));
  EXPECT_TRUE(out.ok()) << out.status().ToString();
  return out.ok() ? *out : cv::Mat1b();
}

TEST(BinariserTest, KeepsTheNearSideOfAStepAndDropsTheFarSideNextToIt) {
  // A near (bright) surface left of a far (dark) one, framed by empty pixels.
  cv::Mat1b gray = cv::Mat1b::zeros(120, 200);
  gray(cv::Rect(10, 10, 90, 100)).setTo(200);
  gray(cv::Rect(100, 10, 90, 100)).setTo(100);
  const Binariser::Params params;  // block 15: a 7 px reach
  const cv::Mat1b binary = ThresholdOk(Binariser(params), gray);
  const int reach = params.block_size_px / 2;
  EXPECT_EQ(cv::countNonZero(binary(cv::Rect(10, 10, 90, 100))), 90 * 100);
  // The far side within the block's reach of the step is off ...
  EXPECT_EQ(cv::countNonZero(binary(cv::Rect(100, 20, reach, 80))), 0);
  // ... and on where its neighbourhood is homogeneous (the offset keeps it on).
  EXPECT_EQ(cv::countNonZero(binary(cv::Rect(100 + 2 * reach, 10, 90 - 2 * reach, 100))),
            (90 - 2 * reach) * 100);
}

TEST(BinariserTest, EmptyPixelsAreNeverOn) {
  cv::Mat1b gray = cv::Mat1b::zeros(100, 100);
  gray(cv::Rect(40, 40, 20, 20)).setTo(150);
  const cv::Mat1b binary = ThresholdOk(Binariser({}), gray);
  // adaptiveThreshold alone turns flat black on (0 > 0 - offset).
  cv::Mat1b raw;
  cv::adaptiveThreshold(gray, raw, 255, cv::ADAPTIVE_THRESH_MEAN_C, cv::THRESH_BINARY, 15, 4.0);
  ASSERT_GT(cv::countNonZero(raw & (gray == 0)), 1000);
  EXPECT_EQ(cv::countNonZero(binary & (gray == 0)), 0);
  EXPECT_EQ(cv::countNonZero(binary), 20 * 20);
}

TEST(BinariserTest, OffsetDecidesHomogeneousAreas) {
  const cv::Mat1b flat(60, 60, uint8_t{120});
  Binariser::Params on;
  on.offset = 4;
  EXPECT_EQ(cv::countNonZero(ThresholdOk(Binariser(on), flat)), 60 * 60);
  Binariser::Params off;
  off.offset = -4;
  EXPECT_EQ(cv::countNonZero(ThresholdOk(Binariser(off), flat)), 0);
}

// Regions of a binary image (8-connected), as the contour follower sees them.
int CountRegions(const cv::Mat1b& binary) {
  cv::Mat labels;
  return cv::connectedComponents(binary, labels, 8) - 1;
}

TEST(BinariserTest, OpeningSplitsAThinBridgeAndRemovesSpecks) {
  cv::Mat1b binary = cv::Mat1b::zeros(80, 120);
  binary(cv::Rect(10, 20, 30, 30)).setTo(255);
  binary(cv::Rect(60, 20, 30, 30)).setTo(255);
  binary(cv::Rect(40, 30, 20, 2)).setTo(255);  // a 2 px bridge
  binary(5, 5) = 255;                          // specks
  binary(cv::Rect(100, 60, 2, 2)).setTo(255);
  ASSERT_EQ(CountRegions(binary), 3);
  Binariser::Params p;
  p.opening_size_px = 3;  // the paper's opening (the default is off, see binariser.h)
  Result<cv::Mat1b> opened = Binariser(p).Open(binary);
  ASSERT_TRUE(opened.ok()) << opened.status().ToString();
  EXPECT_EQ(CountRegions(*opened), 2);
  // The squares themselves survive whole.
  EXPECT_EQ(cv::countNonZero((*opened)(cv::Rect(10, 20, 30, 30))), 30 * 30);
  EXPECT_EQ(cv::countNonZero((*opened)(cv::Rect(60, 20, 30, 30))), 30 * 30);
  EXPECT_EQ(cv::countNonZero(*opened), 2 * 30 * 30);
}

TEST(BinariserTest, OpeningOfSizeOneKeepsTheImage) {
  cv::Mat1b binary = cv::Mat1b::zeros(20, 20);
  binary(3, 4) = 255;
  Binariser::Params p;
  p.opening_size_px = 1;
  Result<cv::Mat1b> opened = Binariser(p).Open(binary);
  ASSERT_TRUE(opened.ok());
  EXPECT_EQ(cv::countNonZero(*opened != binary), 0);
}

TEST(BinariserTest, RejectsBadParamsAndEmptyImages) {
  const auto message = [](auto mutate) {
    Binariser::Params p;
    mutate(p);
    const Status s = p.Validate();
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
    return s.message();
  };
  using P = Binariser::Params;
  EXPECT_EQ(message([](P& p) { p.block_size_px = 14; }).rfind("block_size_px", 0), 0u);
  EXPECT_EQ(message([](P& p) { p.block_size_px = 1; }).rfind("block_size_px", 0), 0u);
  EXPECT_EQ(message([](P& p) { p.offset = NAN; }).rfind("offset", 0), 0u);
  EXPECT_EQ(message([](P& p) { p.opening_size_px = 0; }).rfind("opening_size_px", 0), 0u);
  EXPECT_TRUE(P{}.Validate().ok());

  P bad;
  bad.block_size_px = 4;
  EXPECT_EQ(Binariser(bad).Threshold(WithGray(cv::Mat1b(10, 10, uint8_t{9}))).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(Binariser({}).Threshold(RangeImage{}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Binariser({}).Open(cv::Mat1b()).status().code(), StatusCode::kInvalidArgument);
}

TEST(BinariserTest, ScaledKeepsTheSizesInDegrees) {
  Binariser::Params p;  // 15 px block, no opening
  EXPECT_EQ(p.Scaled(1.0).block_size_px, 15);
  EXPECT_EQ(p.Scaled(1.04).block_size_px, 15);  // the 3DLS: 4.16 px/deg for 4
  EXPECT_EQ(p.Scaled(2.5).block_size_px, 37);   // 37.5 to the nearest odd
  EXPECT_EQ(p.Scaled(0.1).block_size_px, 3);    // the least OpenCV takes
  EXPECT_EQ(p.Scaled(2.5).opening_size_px, 1);  // no opening stays none
  EXPECT_EQ(p.Scaled(2.5).offset, p.offset);
  p.opening_size_px = 3;
  EXPECT_EQ(p.Scaled(2.0).opening_size_px, 5);
  EXPECT_EQ(p.Scaled(0.2).opening_size_px, 1);
  for (double f : {0.1, 0.5, 1.0, 2.7, 5.0}) EXPECT_TRUE(p.Scaled(f).Validate().ok()) << f;
}

}  // namespace
}  // namespace silhouette
