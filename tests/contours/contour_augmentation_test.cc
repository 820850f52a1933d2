#include "silhouette/contours/contour_augmentation.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace silhouette {
namespace {

// An "L": a 10 x 40 bar (x 20..29, y 10..49) with a foot to the right (x 30..49,
// y 40..49), as the border follower gives it.
Contour LShape() {
  cv::Mat1b m = cv::Mat1b::zeros(80, 80);
  m(cv::Rect(20, 10, 10, 40)).setTo(255);
  m(cv::Rect(30, 40, 20, 10)).setTo(255);
  std::vector<std::vector<cv::Point>> borders;
  cv::findContours(m, borders, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  Contour c;
  c.points = borders.front();
  c.area_px = cv::contourArea(c.points);
  c.bbox = cv::boundingRect(c.points);
  return c;
}

cv::Mat1b Filled(const Contour& c) {
  cv::Mat1b m = cv::Mat1b::zeros(80, 80);
  cv::drawContours(m, std::vector<std::vector<cv::Point>>{c.points}, 0, cv::Scalar(255),
                   cv::FILLED);
  return m;
}

TEST(ContourAugmentationTest, MirrorAndCutsOfTheOutline) {
  const Contour l = LShape();
  ContourAugmentationParams p;
  p.cuts_from_below = {0.25};
  p.cuts_from_above = {0.5};
  Result<std::vector<Contour>> v = AugmentContour(l, p);
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  ASSERT_EQ(v->size(), 3u);
  // Mirrored in its own box: the foot points left.
  const cv::Mat1b mirrored = Filled((*v)[0]);
  EXPECT_EQ((*v)[0].bbox, l.bbox);
  EXPECT_EQ(mirrored(45, 22), 255);  // foot, now on the left
  EXPECT_EQ(mirrored(45, 47), 255);  // bar, now on the right
  EXPECT_EQ(mirrored(20, 22), 0);
  // Cut a quarter from below: the foot (the bottom 10 rows of 40) is gone.
  EXPECT_EQ((*v)[1].bbox, cv::Rect(20, 10, 10, 30));
  // Cut half from above: bar's lower half and the foot remain.
  EXPECT_EQ((*v)[2].bbox, cv::Rect(20, 30, 30, 20));
}

TEST(ContourAugmentationTest, SmallRemaindersAndDisabledGiveNothing) {
  const Contour l = LShape();
  ContourAugmentationParams p;
  p.mirror = false;
  p.cuts_from_below = {0.9};  // leaves the bar's top: under half the area
  p.cuts_from_above = {};
  Result<std::vector<Contour>> v = AugmentContour(l, p);
  ASSERT_TRUE(v.ok());
  EXPECT_TRUE(v->empty());
  p = {};
  p.enabled = false;
  EXPECT_TRUE(AugmentContour(l, p)->empty());
}

TEST(ContourAugmentationTest, BadParamsAreNamed) {
  ContourAugmentationParams p;
  p.cuts_from_below = {1.5};
  Result<std::vector<Contour>> v = AugmentContour(LShape(), p);
  ASSERT_FALSE(v.ok());
  EXPECT_EQ(v.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(v.status().message().rfind("cuts_from_below", 0), 0u);
  p = {};
  p.min_area_fraction = -1;
  EXPECT_EQ(AugmentContour(LShape(), p).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace silhouette
