// CurveFeatureDetector (Byeon 2010 sec. 3.2) on polygons drawn with cv::fillPoly and traced
// with cv::findContours (CHAIN_APPROX_NONE), as the pipeline's masks are.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "silhouette/stereo/curves/curve_feature_detector.h"

namespace silhouette {
namespace {

constexpr double kPi = std::numbers::pi;

// Tolerances. Position: the brief's 2 px (a drawn vertex is a rounded point; the digitised
// corner can sit a pixel off it; seen: <= 1 px over rotations every 3 deg and scales
// 0.5-2x). Angle: the angle is measured on the smoothed boundary, whose corner sample
// lies ~0.5-1 px inside the corner; at the shortest arms these shapes get (n = 12
// samples, 0.5x) that widens the angle by up to atan(1 / 12) = 0.08 rad, and an arm's
// end on a smoothed digital edge is up to ~0.25 px off it (0.02 rad per arm): 0.15 rad
// (8.6 deg) with margin (seen: <= 0.13 rad, the triangle's 50 deg corner at 0.5x).
constexpr double kPositionTolerancePx = 2.0;
constexpr double kAngleTolerance = 0.15;

std::vector<cv::Point2d> Square(double side) {
  return {{0, 0}, {side, 0}, {side, side}, {0, side}};
}
// Angles 70 deg at (0, 0), 50 deg at (base, 0), 60 deg at the apex.
std::vector<cv::Point2d> Triangle(double base) {
  const double a = 70 * kPi / 180, b = 50 * kPi / 180;
  const double x = base * std::tan(b) / (std::tan(a) + std::tan(b));
  return {{0, 0}, {base, 0}, {x, x * std::tan(a)}};
}
// An L: a side x side square without its top-right quarter; the reflex corner is the
// fourth vertex (side/2, side/2).
std::vector<cv::Point2d> LShape(double side) {
  const double h = side / 2;
  return {{0, 0}, {h, 0}, {h, h}, {side, h}, {side, side}, {0, side}};
}

// The polygon rotated by `degrees` about its centroid, scaled and centred in a 640 x 480
// image, vertices rounded to the pixels fillPoly is given.
std::vector<cv::Point> Placed(const std::vector<cv::Point2d>& polygon, double degrees,
                              double scale) {
  cv::Point2d centre(0, 0);
  for (const cv::Point2d& p : polygon) centre += p;
  centre *= 1.0 / polygon.size();
  const double r = degrees * kPi / 180;
  std::vector<cv::Point> out;
  for (const cv::Point2d& p : polygon) {
    const cv::Point2d d = (p - centre) * scale;
    out.emplace_back(static_cast<int>(std::lround(320 + std::cos(r) * d.x - std::sin(r) * d.y)),
                     static_cast<int>(std::lround(240 + std::sin(r) * d.x + std::cos(r) * d.y)));
  }
  return out;
}

// The outer boundary of the filled polygon, one point per boundary pixel.
std::vector<cv::Point> Boundary(const std::vector<cv::Point>& vertices) {
  cv::Mat1b mask = cv::Mat1b::zeros(480, 640);
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{vertices}, cv::Scalar(255));
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  EXPECT_EQ(contours.size(), 1u);
  return contours.empty() ? std::vector<cv::Point>{} : contours[0];
}

std::vector<cv::Point> Circle(int radius) {
  cv::Mat1b mask = cv::Mat1b::zeros(480, 640);
  cv::circle(mask, {320, 240}, radius, cv::Scalar(255), cv::FILLED);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  return contours.at(0);
}

std::vector<CurveFeature> Detect(const std::vector<cv::Point>& boundary) {
  Result<std::vector<CurveFeature>> f = CurveFeatureDetector({}).Detect(boundary);
  EXPECT_TRUE(f.ok()) << f.status().ToString();
  return f.ok() ? *f : std::vector<CurveFeature>{};
}

// Interior angle at each vertex of a polygon, in [0, 2 pi) (> pi: reflex), from the
// polygon's own orientation.
std::vector<double> InteriorAngles(const std::vector<cv::Point>& v) {
  const size_t n = v.size();
  double area = 0;
  for (size_t i = 0; i < n; ++i) area += v[i].cross(v[(i + 1) % n]);
  std::vector<double> out;
  for (size_t i = 0; i < n; ++i) {
    const cv::Point2d a = v[(i + n - 1) % n] - v[i], b = v[(i + 1) % n] - v[i];
    const double angle = std::atan2(std::abs(a.cross(b)), a.dot(b));
    const bool reflex = (-a).cross(b) * area < 0;  // turns against the orientation
    out.push_back(reflex ? 2 * kPi - angle : angle);
  }
  return out;
}

// Each vertex has exactly one feature within tolerance, with its interior angle, and
// there are no other features.
void ExpectFeaturesAtVertices(const std::vector<cv::Point>& vertices,
                              const std::vector<CurveFeature>& features) {
  ASSERT_EQ(features.size(), vertices.size());
  const std::vector<double> interior = InteriorAngles(vertices);
  for (size_t k = 0; k < vertices.size(); ++k) {
    int hits = 0;
    for (const CurveFeature& f : features) {
      if (cv::norm(f.point - cv::Point2d(vertices[k])) > kPositionTolerancePx) continue;
      ++hits;
      const bool reflex = interior[k] > kPi;
      EXPECT_EQ(f.concave, reflex) << "vertex " << k;
      const double expected = reflex ? 2 * kPi - interior[k] : interior[k];
      EXPECT_NEAR(f.angle_rad, expected, kAngleTolerance) << "vertex " << k;
    }
    EXPECT_EQ(hits, 1) << "vertex " << k << " at " << vertices[k];
  }
}

TEST(CurveFeatureDetectorTest, SquareHasFourRightAngledCorners) {
  const std::vector<cv::Point> v = Placed(Square(120), 0, 1);
  const std::vector<CurveFeature> f = Detect(Boundary(v));
  ExpectFeaturesAtVertices(v, f);
  for (const CurveFeature& c : f) {
    EXPECT_FALSE(c.concave);
    EXPECT_TRUE(c.relative_column == 0.0 || c.relative_column == 1.0) << c.relative_column;
    EXPECT_GE(c.cost, CurveFeatureDetector::Params{}.min_cost);
  }
}

TEST(CurveFeatureDetectorTest, TriangleHasItsThreeAngles) {
  const std::vector<cv::Point> v = Placed(Triangle(160), 0, 1);
  ExpectFeaturesAtVertices(v, Detect(Boundary(v)));
}

TEST(CurveFeatureDetectorTest, LShapeHasOneConcaveCorner) {
  const std::vector<cv::Point> v = Placed(LShape(160), 0, 1);
  const std::vector<CurveFeature> f = Detect(Boundary(v));
  ExpectFeaturesAtVertices(v, f);
  EXPECT_EQ(std::count_if(f.begin(), f.end(), [](const CurveFeature& c) { return c.concave; }), 1);
}

TEST(CurveFeatureDetectorTest, CircleHasFewOrNone) {
  // A circle's cost at the largest scale is ~2 pi * 5 % = 0.31, under min_cost 0.5, at
  // every size whose scales follow its length.
  for (int radius : {25, 50, 100, 200}) {
    EXPECT_EQ(Detect(Circle(radius)).size(), 0u) << "radius " << radius;
  }
  // Smaller circles get scales floored at min_scale_samples, relatively larger, and show
  // the 4 corners of their digitisation at most.
  for (int radius : {10, 15, 20}) {
    EXPECT_LE(Detect(Circle(radius)).size(), 4u) << "radius " << radius;
  }
}

TEST(CurveFeatureDetectorTest, RaggedEdgesAddNoFeatures) {
  // A segmented mask's boundary is ragged: flip 15 % of the square's edge pixels.
  std::mt19937 rng(5);
  std::bernoulli_distribution flip(0.15);
  for (int trial = 0; trial < 10; ++trial) {
    const std::vector<cv::Point> v = Placed(Square(120), 0, 1);
    cv::Mat1b mask = cv::Mat1b::zeros(480, 640);
    cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{v}, cv::Scalar(255));
    cv::Mat1b ragged = mask.clone();
    for (int y = 1; y + 1 < mask.rows; ++y) {
      for (int x = 1; x + 1 < mask.cols; ++x) {
        const uchar m = mask(y, x);
        const bool edge = m != mask(y - 1, x) || m != mask(y + 1, x) || m != mask(y, x - 1) ||
                          m != mask(y, x + 1);
        if (edge && flip(rng)) ragged(y, x) = 255 - m;
      }
    }
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(ragged, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    const auto largest =
        std::max_element(contours.begin(), contours.end(),
                         [](const auto& a, const auto& b) { return a.size() < b.size(); });
    ASSERT_NE(largest, contours.end());
    const std::vector<CurveFeature> f = Detect(*largest);
    ASSERT_EQ(f.size(), 4u) << "trial " << trial;
    for (const CurveFeature& c : f) {
      // A flipped pixel at a corner moves the tip by up to a pixel each way.
      double nearest = 1e9;
      for (const cv::Point& p : v) nearest = std::min(nearest, cv::norm(c.point - cv::Point2d(p)));
      EXPECT_LE(nearest, 2.0 * std::sqrt(2.0)) << "trial " << trial;
      EXPECT_NEAR(c.angle_rad, kPi / 2, kAngleTolerance) << "trial " << trial;
    }
  }
}

TEST(CurveFeatureDetectorTest, EllipseHasTheEndsOfItsMajorAxis) {
  // A broad maximum: 5 px from the end of this 2:1 ellipse its curvature is only ~3 %
  // lower (1.5 (a^2 - b^2) s^2 / b^4), as much as the pixel staircase changes normR at
  // n = 29 (~1 / n), so the feature may sit anywhere within ~5 px of the end (seen: 5).
  for (double degrees : {0.0, 45.0}) {
    cv::Mat1b mask = cv::Mat1b::zeros(480, 640);
    cv::ellipse(mask, {320, 240}, {120, 60}, degrees, 0, 360, cv::Scalar(255), cv::FILLED);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    const std::vector<CurveFeature> f = Detect(contours.at(0));
    ASSERT_EQ(f.size(), 2u) << degrees << " deg";
    const double r = degrees * kPi / 180;
    for (const CurveFeature& c : f) {
      const cv::Point2d end = cv::Point2d(320, 240) + (c.point.x < 320 ? -120.0 : 120.0) *
                                                          cv::Point2d(std::cos(r), std::sin(r));
      EXPECT_LE(cv::norm(c.point - end), 6.0) << c.point << " " << degrees << " deg";
    }
  }
}

TEST(CurveFeatureDetectorTest, ThesisRawFormIsSelectable) {
  // No smoothing, no resampling: eq. (3.3) on the raw pixels. An axis-aligned square
  // is where both forms agree; the scales are then in boundary points.
  CurveFeatureDetector::Params p;
  p.smoothing_sigma_points = 0;
  p.resample_by_arc_length = false;
  const std::vector<cv::Point> v = Placed(Square(120), 0, 1);
  const std::vector<cv::Point> boundary = Boundary(v);
  const Result<std::vector<CurveFeature>> f = CurveFeatureDetector(p).Detect(boundary);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  ExpectFeaturesAtVertices(v, *f);
  const std::array<int, 5> scales = *CurveFeatureDetector(p).Scales(boundary.size());
  for (const CurveFeature& c : *f) {
    EXPECT_EQ(c.scale, scales[c.scale_index]);
    EXPECT_NEAR(c.cost, std::sqrt(2.0), 1e-9);  // 2 cos(45 deg) on straight arms
  }
}

TEST(CurveFeatureDetectorTest, RotationAndScaleKeepCountsAnglesAndPositions) {
  struct Shape {
    const char* name;
    std::vector<cv::Point2d> polygon;
  };
  const std::vector<Shape> shapes = {
      {"square", Square(120)}, {"triangle", Triangle(160)}, {"l", LShape(160)}};
  for (const Shape& s : shapes) {
    for (double degrees : {0.0, 30.0, 90.0, 180.0}) {
      for (double scale : {0.5, 1.0, 2.0}) {
        SCOPED_TRACE(::testing::Message() << s.name << " " << degrees << " deg x" << scale);
        const std::vector<cv::Point> v = Placed(s.polygon, degrees, scale);
        ExpectFeaturesAtVertices(v, Detect(Boundary(v)));
      }
    }
  }
}

TEST(CurveFeatureDetectorTest, ScaleOfAFeatureFollowsTheObjectsSize) {
  // The scales are fractions of the boundary length: n at 2x is about twice n at 1x.
  const std::vector<CurveFeature> one = Detect(Boundary(Placed(Square(100), 0, 1)));
  const std::vector<CurveFeature> two = Detect(Boundary(Placed(Square(100), 0, 2)));
  ASSERT_EQ(one.size(), 4u);
  ASSERT_EQ(two.size(), 4u);
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(one[k].scale_index, two[k].scale_index);
    EXPECT_NEAR(static_cast<double>(two[k].scale) / one[k].scale, 2.0, 0.25);
  }
}

TEST(CurveFeatureDetectorTest, TranslationStartPointAndDirectionDoNotMatter) {
  const std::vector<cv::Point> boundary = Boundary(Placed(LShape(160), 30, 1));
  const std::vector<CurveFeature> base = Detect(boundary);
  ASSERT_EQ(base.size(), 6u);

  std::vector<cv::Point> shifted = boundary;
  for (cv::Point& p : shifted) p += cv::Point(-137, 91);
  const std::vector<CurveFeature> moved = Detect(shifted);
  ASSERT_EQ(moved.size(), base.size());
  for (size_t k = 0; k < base.size(); ++k) {
    EXPECT_EQ(moved[k].point, base[k].point + cv::Point2d(-137, 91));
    // Equal up to rounding: the smoothing's sums see other coordinates.
    EXPECT_NEAR(moved[k].angle_rad, base[k].angle_rad, 1e-9);
    EXPECT_NEAR(moved[k].cost, base[k].cost, 1e-9);
    EXPECT_EQ(moved[k].relative_column, base[k].relative_column);
  }

  std::vector<cv::Point> rotated_start = boundary;
  std::rotate(rotated_start.begin(), rotated_start.begin() + 97, rotated_start.end());
  std::vector<cv::Point> reversed(boundary.rbegin(), boundary.rend());
  for (const std::vector<cv::Point>* other : {&rotated_start, &reversed}) {
    const std::vector<CurveFeature> f = Detect(*other);
    ASSERT_EQ(f.size(), base.size());
    for (const CurveFeature& b : base) {
      const auto same = std::find_if(f.begin(), f.end(), [&](const CurveFeature& c) {
        return cv::norm(c.point - b.point) <= 1.0 && c.concave == b.concave;
      });
      ASSERT_NE(same, f.end()) << b.point;
      EXPECT_NEAR(same->angle_rad, b.angle_rad, kAngleTolerance);
    }
  }
}

TEST(CurveFeatureDetectorTest, ScalesAreFractionsOfTheBoundaryLength) {
  const CurveFeatureDetector d({});
  const Result<std::array<int, 5>> large = d.Scales(1500);
  ASSERT_TRUE(large.ok());
  EXPECT_EQ(*large, (std::array<int, 5>{19, 27, 38, 53, 75}));  // 5 % / sqrt(2)^k
  const Result<std::array<int, 5>> small = d.Scales(20);
  ASSERT_TRUE(small.ok());
  EXPECT_EQ(*small, (std::array<int, 5>{5, 6, 7, 8, 9}));  // min_scale_samples, +1, ...
  EXPECT_EQ(d.Scales(18).status().code(), StatusCode::kInvalidArgument);  // 2 * 9 >= 18
}

TEST(CurveFeatureDetectorTest, DegenerateBoundariesAreRejected) {
  const CurveFeatureDetector d({});
  EXPECT_EQ(d.Detect({}).status().code(), StatusCode::kInvalidArgument);

  std::vector<cv::Point> tiny = Boundary(Placed(Square(3), 0, 1));  // 12 points
  ASSERT_LT(tiny.size(), 20u);
  const Result<std::vector<CurveFeature>> t = d.Detect(tiny);
  EXPECT_EQ(t.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(t.status().message().find("min_boundary_points"), std::string::npos);

  // 8-connected but no arc to measure: every point the same.
  const std::vector<cv::Point> still(30, cv::Point(7, 9));
  EXPECT_EQ(d.Detect(still).status().code(), StatusCode::kInvalidArgument);

  // CHAIN_APPROX_SIMPLE's corner points are not one point per pixel.
  std::vector<cv::Point> corners = {{0, 0}, {100, 0}, {100, 100}, {0, 100}};
  for (int k = 0; k < 20; ++k) corners.emplace_back(0, 99 - k);
  const Result<std::vector<CurveFeature>> c = d.Detect(corners);
  EXPECT_EQ(c.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(c.status().message().find("8-neighbours"), std::string::npos);
}

TEST(CurveFeatureDetectorTest, ValidateRejectsBadParams) {
  const auto rejects = [](auto change, const char* field) {
    CurveFeatureDetector::Params p;
    change(p);
    const Status s = p.Validate();
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << field;
    EXPECT_NE(s.message().find(field), std::string::npos) << s.message();
    // Detect reports it too rather than running with it.
    const Result<std::vector<CurveFeature>> f =
        CurveFeatureDetector(p).Detect(Boundary(Placed(Square(100), 0, 1)));
    EXPECT_EQ(f.status().code(), StatusCode::kInvalidArgument) << field;
  };
  EXPECT_TRUE(CurveFeatureDetector::Params{}.Validate().ok());
  using P = CurveFeatureDetector::Params;
  rejects([](P& p) { p.largest_scale_fraction = 0; }, "largest_scale_fraction");
  rejects([](P& p) { p.largest_scale_fraction = 0.5; }, "largest_scale_fraction");
  rejects([](P& p) { p.largest_scale_fraction = std::nan(""); }, "largest_scale_fraction");
  rejects([](P& p) { p.scale_ratio = 1.0; }, "scale_ratio");
  rejects([](P& p) { p.scale_ratio = 0.5; }, "scale_ratio");
  rejects([](P& p) { p.min_scale_samples = 0; }, "min_scale_samples");
  rejects([](P& p) { p.window_fraction = 0; }, "window_fraction");
  rejects([](P& p) { p.min_cost = -0.1; }, "min_cost");
  rejects([](P& p) { p.min_cost = INFINITY; }, "min_cost");
  rejects([](P& p) { p.min_boundary_points = 10; }, "min_boundary_points");
}

}  // namespace
}  // namespace silhouette
