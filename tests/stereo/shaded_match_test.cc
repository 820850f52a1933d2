// The kShadedMean match rule (silhouette/stereo/colour/shaded_match.h), eight pixels per
// step, against the rule in double precision, on random colours and on colours drawn
// near the decision boundaries; odd image widths exercise the scalar tail.
#include "silhouette/stereo/colour/shaded_match.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace silhouette::internal {
namespace {

// The rule in double precision from the stored means; -1 where a colour lies within
// 0.01 of a decision boundary (float rounding, or fused multiply-adds in the AVX2
// clone, may then decide either way).
int ReferenceLabel(const cv::Vec3b& bgr, const std::vector<Rgb>& means, double tol) {
  const Rgb x(bgr[2], bgr[1], bgr[0]);
  std::vector<double> d;
  for (const Rgb& m : means) {
    const double k = m.squaredNorm() >= 1 ? std::clamp(x.dot(m) / m.squaredNorm(), 0.4, 1.6) : 1.0;
    d.push_back((x - k * m).norm());
  }
  if (d.size() == 1) d.push_back(tol + 1);
  const double eps = 0.01;
  if (std::abs(d[0] - tol) < eps || std::abs(d[1] - tol) < eps) return -1;
  if (std::min(d[0], d[1]) > tol) return 0;
  if (std::abs(d[0] - d[1]) < eps) return -1;
  return d[0] <= d[1] ? 1 : 2;
}

int Disagreements(const cv::Mat& bgr, const std::vector<Rgb>& means, double tol) {
  std::vector<ShadedRegion> regions;
  for (const Rgb& m : means) regions.push_back(MakeShadedRegion(m, 0.4, 1.6));
  const cv::Mat labels = ShadedMatchLabels(bgr, regions, tol);
  int bad = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      const int want = ReferenceLabel(bgr.at<cv::Vec3b>(y, x), means, tol);
      bad += want >= 0 && labels.at<uint8_t>(y, x) != want;
    }
  }
  return bad;
}

TEST(ShadedMatchTest, AgreesWithTheRuleInDoublePrecision) {
  // Random colours, and colours scattered around each mean's segment (most near the
  // tolerance's surface and between the two regions).
  const std::vector<Rgb> means = {{30, 160, 40}, {30, 50, 210}, {0.5, 0.2, 0.1}, {250, 250, 250}};
  cv::RNG rng(3);
  cv::Mat random(300, 301, CV_8UC3);
  rng.fill(random, cv::RNG::UNIFORM, 0, 256);
  cv::Mat near(300, 307, CV_8UC3);
  for (int y = 0; y < near.rows; ++y) {
    for (int x = 0; x < near.cols; ++x) {
      const Rgb m = means[(x + y) % 2];
      const Rgb c =
          rng.uniform(0.4, 1.6) * m + Rgb(rng.gaussian(25), rng.gaussian(25), rng.gaussian(25));
      const Rgb q = c.cwiseMax(0).cwiseMin(255);
      near.at<cv::Vec3b>(y, x) =
          cv::Vec3b(std::lround(q.z()), std::lround(q.y()), std::lround(q.x()));
    }
  }
  int labelled = 0;
  for (const std::vector<int>& pick : std::vector<std::vector<int>>{{0}, {0, 1}, {2}, {3, 0}}) {
    std::vector<Rgb> picked;
    for (int i : pick) picked.push_back(means[i]);
    for (double tol : {10.0, 30.0}) {
      EXPECT_EQ(Disagreements(random, picked, tol), 0) << pick.size() << " regions, tol " << tol;
      EXPECT_EQ(Disagreements(near, picked, tol), 0) << pick.size() << " regions, tol " << tol;
      std::vector<ShadedRegion> regions;
      for (const Rgb& m : picked) regions.push_back(MakeShadedRegion(m, 0.4, 1.6));
      labelled += cv::countNonZero(ShadedMatchLabels(near, regions, tol));
    }
  }
  EXPECT_GT(labelled, 10000) << "the near colours do hit the regions";
}

TEST(ShadedMatchTest, ScaledColoursMatchAndOthersDoNot) {
  const std::vector<ShadedRegion> green = {MakeShadedRegion(Rgb(30, 160, 40), 0.4, 1.6)};
  auto label = [&](int r, int g, int b) {
    cv::Mat px(1, 1, CV_8UC3, cv::Scalar(b, g, r));
    return ShadedMatchLabels(px, green, 30).at<uint8_t>(0, 0);
  };
  EXPECT_EQ(label(30, 160, 40), 1);
  EXPECT_EQ(label(21, 112, 28), 1);   // 0.7x
  EXPECT_EQ(label(39, 208, 52), 1);   // 1.3x
  EXPECT_EQ(label(45, 240, 60), 1);   // 1.5x
  EXPECT_EQ(label(6, 32, 8), 0);      // 0.2x: beyond gain_min, nearly black
  EXPECT_EQ(label(30, 160, 120), 0);  // another hue
  EXPECT_EQ(label(128, 128, 128), 0);
}

}  // namespace
}  // namespace silhouette::internal
