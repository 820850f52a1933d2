#include "silhouette/stereo/scale/object_scale.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace silhouette {
namespace {

std::vector<StereoMatch> At(const std::vector<Eigen::Vector3d>& points) {
  std::vector<StereoMatch> out;
  for (size_t i = 0; i < points.size(); ++i) {
    StereoMatch m;
    m.left = m.right = static_cast<int>(i);
    m.point = points[i];
    out.push_back(m);
  }
  return out;
}

// The corners of a 0.4 x 0.3 x 0.2 m box at 1.5 m, axis-aligned.
std::vector<Eigen::Vector3d> Box() {
  std::vector<Eigen::Vector3d> p;
  for (int k = 0; k < 8; ++k) {
    p.emplace_back((k & 1) ? 0.2 : -0.2, (k & 2) ? 0.15 : -0.15, 1.5 + ((k & 4) ? 0.1 : -0.1));
  }
  return p;
}

TEST(ObjectScaleTest, MaximumPairwiseDistance) {
  Result<ObjectScaleMeasurement> s = ObjectScale({}).Measure(At(Box()));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_NEAR(s->scale_m, std::sqrt(0.16 + 0.09 + 0.04), 1e-12);
  // The span is a space diagonal: corners k and 7 - k.
  EXPECT_EQ(s->first + s->second, 7);
  EXPECT_EQ(s->points_used, 8);
  EXPECT_NEAR(s->median_depth_m, 1.5, 1e-12);

  // Two points: their distance.
  s = ObjectScale({}).Measure(At({{0, 0, 1}, {0.3, 0.4, 1}}));
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(s->scale_m, 0.5, 1e-12);
}

TEST(ObjectScaleTest, OccludingCornersOffTheDiagonalKeepsTheScale) {
  std::vector<Eigen::Vector3d> box = Box();
  // Hide three corners, none of the 0-7 diagonal (sec. 3.3's argument for the maximum).
  box.erase(box.begin() + 4);
  box.erase(box.begin() + 2);
  box.erase(box.begin() + 1);
  Result<ObjectScaleMeasurement> s = ObjectScale({}).Measure(At(box));
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(s->scale_m, std::sqrt(0.29), 1e-12);
}

TEST(ObjectScaleTest, DepthOutlierSetsTheScaleUnlessRejected) {
  std::vector<Eigen::Vector3d> box = Box();
  box.emplace_back(0.0, 0.0, 4.0);  // a mismatch triangulated 2.5 m too far
  Result<ObjectScaleMeasurement> thesis = ObjectScale({}).Measure(At(box));
  ASSERT_TRUE(thesis.ok());
  EXPECT_GT(thesis->scale_m, 2.0);

  ObjectScale::Params p;
  p.max_depth_from_median_m = 0.5;
  Result<ObjectScaleMeasurement> robust = ObjectScale(p).Measure(At(box));
  ASSERT_TRUE(robust.ok());
  EXPECT_NEAR(robust->scale_m, std::sqrt(0.29), 1e-12);
  EXPECT_EQ(robust->points_used, 8);
}

TEST(ObjectScaleTest, TooFewMatches) {
  for (const std::vector<Eigen::Vector3d>& points :
       {std::vector<Eigen::Vector3d>{}, std::vector<Eigen::Vector3d>{{0, 0, 1}}}) {
    Result<ObjectScaleMeasurement> s = ObjectScale({}).Measure(At(points));
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.status().code(), StatusCode::kFailedPrecondition);
    EXPECT_NE(s.status().message().find("too few stereo matches"), std::string::npos);
  }
  // Enough matches, but rejection leaves one.
  ObjectScale::Params p;
  p.max_depth_from_median_m = 0.1;
  Result<ObjectScaleMeasurement> s = ObjectScale(p).Measure(At({{0, 0, 1}, {0, 0, 3}, {0, 0, 6}}));
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(s.status().message().find("median depth"), std::string::npos) << s.status().ToString();
}

TEST(ObjectScaleTest, BadInput) {
  std::vector<StereoMatch> m = At(Box());
  m[5].point.y() = std::numeric_limits<double>::quiet_NaN();
  Result<ObjectScaleMeasurement> s = ObjectScale({}).Measure(m);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.status().message().find("matches[5].point"), std::string::npos);

  ObjectScale::Params p;
  p.min_matches = 1;
  EXPECT_NE(p.Validate().message().find("object_scale.min_matches"), std::string::npos);
  EXPECT_EQ(ObjectScale(p).Measure(At(Box())).status().code(), StatusCode::kInvalidArgument);
  p = {};
  p.max_depth_from_median_m = -1;
  EXPECT_NE(p.Validate().message().find("object_scale.max_depth_from_median_m"), std::string::npos);
  p.max_depth_from_median_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(p.Validate().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(ObjectScale::Params{}.Validate().ok());
}

TEST(ObjectScaleTest, ErrorPValues) {
  auto e = [](double a, double b) {
    Result<double> r = ErrorP(a, b);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return r.ok() ? *r : std::numeric_limits<double>::quiet_NaN();
  };
  EXPECT_DOUBLE_EQ(e(0.54, 0.54), 0.0);
  EXPECT_DOUBLE_EQ(e(2.0, 1.0), 100.0 / 3.0);
  EXPECT_DOUBLE_EQ(e(1.0, 2.0), 100.0 / 3.0);
  EXPECT_DOUBLE_EQ(e(1.0, 3.0), 50.0);
  EXPECT_DOUBLE_EQ(e(0.0, 0.7), 100.0);
  EXPECT_NEAR(e(0.50, 0.51), 100.0 * 0.01 / 1.01, 1e-12);

  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_NE(ErrorP(-1, 1).status().message().find("train_d"), std::string::npos);
  EXPECT_NE(ErrorP(1, nan).status().message().find("test_d"), std::string::npos);
  EXPECT_EQ(ErrorP(inf, 1).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ErrorP(0, 0).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace silhouette
