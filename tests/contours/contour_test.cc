#include "silhouette/contours/contour.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "silhouette/contours/contour_extractor.h"

namespace silhouette {
namespace {

Contour OnlyContour(const cv::Mat1b& binary) {
  ContourExtractor::Params p;
  p.min_area_px = 0;
  p.min_points = 1;
  Result<std::vector<Contour>> contours = ContourExtractor(p).Extract(binary);
  EXPECT_TRUE(contours.ok());
  EXPECT_EQ(contours->size(), 1u);
  return contours->empty() ? Contour{} : contours->front();
}

TEST(ContourTest, MaskCoversTheRegionExactly) {
  cv::Mat1b blob = cv::Mat1b::zeros(100, 120);
  cv::circle(blob, cv::Point(50, 45), 30, 255, cv::FILLED);
  cv::Mat1b l_shape = cv::Mat1b::zeros(100, 120);
  l_shape(cv::Rect(10, 10, 15, 70)).setTo(255);
  l_shape(cv::Rect(10, 65, 80, 15)).setTo(255);
  for (const cv::Mat1b& region : {blob, l_shape}) {
    const cv::Mat1b mask = ContourMask(OnlyContour(region), region.size());
    ASSERT_EQ(mask.size(), region.size());
    EXPECT_EQ(cv::countNonZero(mask != region), 0);
  }
}

TEST(ContourTest, MaskFillsHoles) {
  cv::Mat1b ring = cv::Mat1b::zeros(60, 60);
  ring(cv::Rect(10, 10, 40, 40)).setTo(255);
  ring(cv::Rect(20, 20, 20, 20)).setTo(0);
  EXPECT_EQ(cv::countNonZero(ContourMask(OnlyContour(ring), ring.size())), 40 * 40);
}

TEST(ContourTest, EmptyContourGivesEmptyMask) {
  const cv::Mat1b mask = ContourMask(Contour{}, cv::Size(7, 5));
  EXPECT_EQ(mask.size(), cv::Size(7, 5));
  EXPECT_EQ(cv::countNonZero(mask), 0);
}

TEST(ContourTest, FloatPointsKeepOrderAndValues) {
  Contour c;
  c.points = {{1, 2}, {3, 4}, {-5, 6}};
  const std::vector<cv::Point2f> f = ToFloatPoints(c);
  ASSERT_EQ(f.size(), 3u);
  for (size_t i = 0; i < f.size(); ++i) {
    EXPECT_EQ(f[i].x, static_cast<float>(c.points[i].x));
    EXPECT_EQ(f[i].y, static_cast<float>(c.points[i].y));
  }
}

}  // namespace
}  // namespace silhouette
