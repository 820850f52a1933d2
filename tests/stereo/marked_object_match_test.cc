#include "silhouette/stereo/scale/marked_object_match.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

namespace silhouette {
namespace {

// A noise-textured background (the same in both views: a far wall) and a flat-coloured
// box, `disparity` px further left in the right view.
struct Scene {
  cv::Mat left, right, mask;
};

Scene BoxScene(int disparity, bool box_in_right = true) {
  Scene s;
  cv::Mat noise(240, 320, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(255));
  s.left = noise.clone();
  s.right = noise.clone();
  const cv::Rect box(150, 60, 60, 120);
  s.left(box).setTo(cv::Scalar(40, 120, 200));
  if (box_in_right) s.right(box - cv::Point(disparity, 0)).setTo(cv::Scalar(40, 120, 200));
  s.mask = cv::Mat::zeros(s.left.size(), CV_8UC1);
  s.mask(box).setTo(255);
  return s;
}

TEST(MarkedObjectMatchTest, FindsTheMarkedBoxAtItsDisparity) {
  const Scene s = BoxScene(37);
  Result<MarkedObjectMatch> m = MatchMarkedObject(s.left, s.right, s.mask);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->disparity_px, 37);
  EXPECT_LT(m->mean_difference, 1.0);
  cv::Mat expected = cv::Mat::zeros(s.mask.size(), CV_8UC1);
  expected(cv::Rect(150 - 37, 60, 60, 120)).setTo(255);
  EXPECT_EQ(cv::countNonZero(m->right_mask != expected), 0);
}

TEST(MarkedObjectMatchTest, AnObjectMissingFromTheRightViewIsRefusedWithAReason) {
  const Scene s = BoxScene(37, false);
  Result<MarkedObjectMatch> m = MatchMarkedObject(s.left, s.right, s.mask);
  ASSERT_EQ(m.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(m.status().message().find("not found along its rows"), std::string::npos)
      << m.status().message();
  EXPECT_NE(m.status().message().find("hidden in the right view"), std::string::npos);
}

TEST(MarkedObjectMatchTest, BadInputIsNamed) {
  const Scene s = BoxScene(10);
  EXPECT_EQ(MatchMarkedObject(s.left, cv::Mat(), s.mask).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_NE(MatchMarkedObject(s.left, s.right, cv::Mat::zeros(s.mask.size(), CV_8UC1))
                .status()
                .message()
                .find("marks no pixel"),
            std::string::npos);
  EXPECT_NE(MatchMarkedObject(s.left, s.right, cv::Mat(10, 10, CV_8UC1, cv::Scalar(255)))
                .status()
                .message()
                .find("mask"),
            std::string::npos);
  MarkedObjectMatchParams p;
  p.max_disparity_px = 0;
  EXPECT_NE(
      MatchMarkedObject(s.left, s.right, s.mask, p).status().message().find("max_disparity_px"),
      std::string::npos);
}

}  // namespace
}  // namespace silhouette
