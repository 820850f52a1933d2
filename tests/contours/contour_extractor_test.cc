#include "silhouette/contours/contour_extractor.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace silhouette {
namespace {

ContourExtractor::Params AllRegions() {
  ContourExtractor::Params p;
  p.min_area_px = 0;
  p.min_points = 1;
  return p;
}

std::vector<Contour> ExtractOk(const ContourExtractor& e, const cv::Mat1b& binary) {
  Result<std::vector<Contour>> out = e.Extract(binary);
  EXPECT_TRUE(out.ok()) << out.status().ToString();
  return out.ok() ? *out : std::vector<Contour>{};
}

TEST(ContourExtractorTest, OneContourPerRegionByDecreasingArea) {
  cv::Mat1b binary = cv::Mat1b::zeros(120, 160);
  const cv::Rect small(10, 10, 20, 20), large(50, 20, 40, 30), flat(20, 90, 60, 10);
  for (const cv::Rect& r : {small, large, flat}) binary(r).setTo(255);
  const std::vector<Contour> contours = ExtractOk(ContourExtractor(AllRegions()), binary);
  ASSERT_EQ(contours.size(), 3u);
  // The border runs through the outer pixel centres: a w x h block encloses (w-1)(h-1).
  EXPECT_EQ(contours[0].bbox, large);
  EXPECT_DOUBLE_EQ(contours[0].area_px, 39.0 * 29.0);
  EXPECT_EQ(contours[1].bbox, flat);
  EXPECT_DOUBLE_EQ(contours[1].area_px, 59.0 * 9.0);
  EXPECT_EQ(contours[2].bbox, small);
  EXPECT_DOUBLE_EQ(contours[2].area_px, 19.0 * 19.0);
  // Every border pixel is kept (CHAIN_APPROX_NONE): the perimeter in pixels.
  EXPECT_EQ(contours[0].points.size(), 2u * (39 + 29));
}

// A ring with a block inside its hole: the block is an outer border too.
cv::Mat1b RingWithIsland() {
  cv::Mat1b binary = cv::Mat1b::zeros(120, 120);
  binary(cv::Rect(10, 10, 100, 100)).setTo(255);
  binary(cv::Rect(25, 25, 70, 70)).setTo(0);
  binary(cv::Rect(45, 45, 30, 30)).setTo(255);
  return binary;
}

TEST(ContourExtractorTest, CcompPutsRegionsInsideHolesAtTheTopLevel) {
  // The claim the extractor relies on, checked on OpenCV itself.
  std::vector<std::vector<cv::Point>> borders;
  std::vector<cv::Vec4i> hierarchy;
  cv::findContours(RingWithIsland(), borders, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);
  ASSERT_EQ(borders.size(), 3u);  // ring outside, ring hole, island
  int top = 0, holes = 0;
  for (size_t i = 0; i < borders.size(); ++i) {
    if (hierarchy[i][3] == -1) {
      ++top;
    } else {
      ++holes;
      EXPECT_EQ(hierarchy[hierarchy[i][3]][3], -1);  // only two levels
    }
  }
  EXPECT_EQ(top, 2);
  EXPECT_EQ(holes, 1);
  // RETR_TREE, in contrast, nests the island under the hole.
  cv::findContours(RingWithIsland(), borders, hierarchy, cv::RETR_TREE, cv::CHAIN_APPROX_NONE);
  int tree_top = 0;
  for (const cv::Vec4i& h : hierarchy) tree_top += h[3] == -1;
  EXPECT_EQ(tree_top, 1);
}

TEST(ContourExtractorTest, FindsTheRegionInsideAHoleButNotTheHole) {
  const std::vector<Contour> contours = ExtractOk(ContourExtractor(AllRegions()), RingWithIsland());
  ASSERT_EQ(contours.size(), 2u);
  EXPECT_EQ(contours[0].bbox, cv::Rect(10, 10, 100, 100));
  EXPECT_EQ(contours[1].bbox, cv::Rect(45, 45, 30, 30));
  EXPECT_DOUBLE_EQ(contours[1].area_px, 29.0 * 29.0);
}

TEST(ContourExtractorTest, RegionAtTheImageEdgeIsFound) {
  cv::Mat1b binary = cv::Mat1b::zeros(50, 50);
  binary(cv::Rect(0, 0, 20, 50)).setTo(255);
  const std::vector<Contour> contours = ExtractOk(ContourExtractor(AllRegions()), binary);
  ASSERT_EQ(contours.size(), 1u);
  EXPECT_EQ(contours[0].bbox, cv::Rect(0, 0, 20, 50));
}

TEST(ContourExtractorTest, DropsSmallAreasAndShortBorders) {
  cv::Mat1b binary = cv::Mat1b::zeros(100, 100);
  binary(cv::Rect(5, 5, 30, 30)).setTo(255);  // area 841, 116 points
  binary(cv::Rect(50, 5, 8, 8)).setTo(255);   // area 49, 28 points
  binary(cv::Rect(5, 60, 80, 2)).setTo(255);  // area 79, 158 points
  ContourExtractor::Params by_area = AllRegions();
  by_area.min_area_px = 60;
  std::vector<Contour> kept = ExtractOk(ContourExtractor(by_area), binary);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0].bbox, cv::Rect(5, 5, 30, 30));
  EXPECT_EQ(kept[1].bbox, cv::Rect(5, 60, 80, 2));
  ContourExtractor::Params by_points = AllRegions();
  by_points.min_points = 120;
  kept = ExtractOk(ContourExtractor(by_points), binary);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].bbox, cv::Rect(5, 60, 80, 2));
  // Defaults drop all but the large block.
  EXPECT_EQ(ExtractOk(ContourExtractor({}), binary).size(), 1u);
}

TEST(ContourExtractorTest, RejectsBadParamsAndEmptyImages) {
  ContourExtractor::Params p;
  p.min_area_px = -1;
  Status s = p.Validate();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message().rfind("min_area_px", 0), 0u);
  p = {};
  p.min_points = 0;
  s = p.Validate();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message().rfind("min_points", 0), 0u);
  EXPECT_EQ(ContourExtractor(p).Extract(cv::Mat1b::zeros(10, 10)).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ContourExtractor({}).Extract(cv::Mat1b()).status().code(),
            StatusCode::kInvalidArgument);
  Result<std::vector<Contour>> none = ContourExtractor({}).Extract(cv::Mat1b::zeros(10, 10));
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
}

TEST(ContourExtractorTest, ScaledAreaFollowsTheSolidAngle) {
  ContourExtractor::Params p;
  EXPECT_DOUBLE_EQ(p.Scaled(2.0).min_area_px, 4 * p.min_area_px);
  EXPECT_EQ(p.Scaled(2.0).min_points, p.min_points);
}

}  // namespace
}  // namespace silhouette
