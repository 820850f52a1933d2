#include "silhouette/scan/ring_organizer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <set>

#include "silhouette/scan/organizer.h"
#include "silhouette/scan/ring_viewpoint.h"
#include "tests/scan/scan_test_util.h"

namespace silhouette {
namespace {

using testing_util::FromPolar;
using testing_util::kDeg;
using testing_util::MakeTwoUnitSweep;
using testing_util::RowMedianElevation;
using testing_util::TwoUnitSweep;

const float kNaN = std::numeric_limits<float>::quiet_NaN();

// Every usable point has a cell of its own that holds exactly it; each row holds one
// ring id. Returns the ring id of each row (-1 for an empty row).
std::vector<int> ExpectEveryPointInItsOwnCell(const Scan& s,
                                              const std::vector<Eigen::Vector3f>& points,
                                              const std::vector<int>& rings,
                                              const std::vector<int>& cell_of_point) {
  std::vector<int> ring_of_row(s.height, -1);
  std::set<int> cells;
  int usable = 0;
  EXPECT_EQ(cell_of_point.size(), points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const bool ok = points[i].allFinite() && points[i].squaredNorm() > 0;
    if (!ok) {
      EXPECT_EQ(cell_of_point[i], -1) << i;
      continue;
    }
    ++usable;
    const int cell = cell_of_point[i];
    EXPECT_GE(cell, 0);
    EXPECT_LT(cell, s.size());
    if (cell < 0 || cell >= s.size()) continue;
    EXPECT_TRUE(cells.insert(cell).second) << "point " << i << " shares cell " << cell;
    EXPECT_TRUE(s.IsValid(cell));
    EXPECT_EQ(s.points[cell], points[i]) << i;
    int& r = ring_of_row[cell / s.width];
    if (r < 0) r = rings[i];
    EXPECT_EQ(r, rings[i]) << "row " << cell / s.width << " mixes rings";
  }
  EXPECT_EQ(s.CountValid(), usable);
  return ring_of_row;
}

TEST(RingOrganizerParamsTest, ValidateNamesBadField) {
  EXPECT_TRUE(RingOrganizer::Params{}.Validate().ok());
  RingOrganizer::Params p;
  p.columns = -1;
  EXPECT_NE(p.Validate().message().find("RingOrganizer.columns"), std::string::npos);
  p = {};
  p.viewpoint.x() = kNaN;
  EXPECT_NE(p.Validate().message().find("RingOrganizer.viewpoint"), std::string::npos);
  EXPECT_EQ(RingOrganizer(p).Organize({Eigen::Vector3f(1, 0, 0)}, {0}).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(RingOrganizerTest, BadInputIsInvalidArgument) {
  const RingOrganizer org({});
  const std::vector<Eigen::Vector3f> two = {{1, 0, 0}, {0, 1, 0}};
  Result<Scan> r = org.Organize(two, {0});
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("1 ring ids for 2 points"), std::string::npos)
      << r.status().message();
  r = org.Organize(two, {0, -1});
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("rings[1]: beam id -1"), std::string::npos);
  r = org.Organize(two, {RingOrganizer::kMaxRingId + 1, 0});
  EXPECT_NE(r.status().message().find("rings[0]: beam id 65536"), std::string::npos);
  // An id near INT_MAX is refused as well (the ring centre fit leaves it out rather than
  // sizing a table by it).
  r = org.Organize(two, {2147483647, 0});
  EXPECT_NE(r.status().message().find("rings[0]: beam id 2147483647"), std::string::npos);
  r = org.Organize({Eigen::Vector3f::Constant(kNaN), Eigen::Vector3f::Zero()}, {0, 1});
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("no finite non-zero point"), std::string::npos);
  EXPECT_EQ(org.Organize({}, {}).status().code(), StatusCode::kInvalidArgument);
  // More rings than any lidar has beams.
  std::vector<Eigen::Vector3f> many;
  std::vector<int> ids;
  for (int i = 0; i <= RingOrganizer::kMaxRings; ++i) {
    many.push_back(FromPolar(0.001 * i, 0.0, 5.0));
    ids.push_back(i);
  }
  r = org.Organize(many, ids);
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("distinct ring ids"), std::string::npos);
  // A grid above the cell cap is refused before it is allocated.
  RingOrganizer::Params huge;
  huge.columns = (1 << 23) + 1;  // x 2 rings: one cell over the cap
  r = RingOrganizer(huge).Organize(two, {0, 1});
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("RingOrganizer.columns"), std::string::npos);
}

// Two interleaved units with different tilts, ring ids not in elevation order, list in
// firing order with missing returns: a row per ring by rising elevation, every point
// kept, rows line up by azimuth.
TEST(RingOrganizerTest, TwoTiltedUnitsGiveOneRowPerRingByElevation) {
  const double tilt[2] = {4.0, -3.0};
  const TwoUnitSweep sweep = MakeTwoUnitSweep(1800, tilt, 0.1);
  std::vector<int> cell;
  Result<Scan> r = RingOrganizer({}).Organize(sweep.points, sweep.rings, &cell);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->height, 64);
  // One column per firing (0.2 deg): extent over the median step, +1.
  EXPECT_NEAR(r->width, 1800, 3);
  EXPECT_TRUE(r->Validate().ok());
  const std::vector<int> ring_of_row =
      ExpectEveryPointInItsOwnCell(*r, sweep.points, sweep.rings, cell);
  EXPECT_EQ(r->CountValid(), static_cast<int>(sweep.points.size()));
  // The rows follow the beams' elevations (the tilts move the medians by < 0.1 deg).
  std::vector<int> by_elevation(64);
  std::iota(by_elevation.begin(), by_elevation.end(), 0);
  std::sort(by_elevation.begin(), by_elevation.end(),
            [&](int a, int b) { return sweep.beam_elevation[a] < sweep.beam_elevation[b]; });
  EXPECT_EQ(ring_of_row, by_elevation);
  for (int row = 1; row < r->height; ++row) {
    EXPECT_LT(RowMedianElevation(*r, row - 1), RowMedianElevation(*r, row)) << row;
  }
  // Columns are azimuth in every row (no ring drifts against the others): azimuth less
  // the column's share of the turn is the same for all points, to 3 columns.
  auto residual = [&](size_t i) {
    const Eigen::Vector3f& q = sweep.points[i];
    return std::atan2(q.y(), q.x()) - 2 * M_PI * (cell[i] % r->width) / r->width;
  };
  double sx = 0, sy = 0;
  for (size_t i = 0; i < sweep.points.size(); ++i) {
    sx += std::cos(residual(i));
    sy += std::sin(residual(i));
  }
  const double rotation = std::atan2(sy, sx);
  double worst = 0;
  for (size_t i = 0; i < sweep.points.size(); ++i) {
    const double d = std::remainder(residual(i) - rotation, 2 * M_PI);
    worst = std::max(worst, std::abs(d) / (2 * M_PI / r->width));
  }
  EXPECT_LE(worst, 3);
}

// The list order does not matter: shuffled points and ids give the same cells.
TEST(RingOrganizerTest, ShuffledListGivesTheSameGrid) {
  const double tilt[2] = {2.0, -1.0};
  const TwoUnitSweep sweep = MakeTwoUnitSweep(900, tilt, 0.05);
  std::vector<int> cell;
  Result<Scan> a = RingOrganizer({}).Organize(sweep.points, sweep.rings, &cell);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  std::vector<size_t> perm(sweep.points.size());
  std::iota(perm.begin(), perm.end(), 0);
  std::mt19937 rng(7);
  std::shuffle(perm.begin(), perm.end(), rng);
  std::vector<Eigen::Vector3f> points;
  std::vector<int> rings;
  for (size_t k : perm) {
    points.push_back(sweep.points[k]);
    rings.push_back(sweep.rings[k]);
  }
  std::vector<int> shuffled_cell;
  Result<Scan> b = RingOrganizer({}).Organize(points, rings, &shuffled_cell);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  ASSERT_EQ(a->width, b->width);
  ASSERT_EQ(a->height, b->height);
  for (size_t k = 0; k < perm.size(); ++k) ASSERT_EQ(shuffled_cell[k], cell[perm[k]]) << k;
  EXPECT_EQ(a->valid, b->valid);
}

// Crowded azimuths (a sensor off the frame's origin, two returns per firing) keep every
// point, in azimuth order along the row, near its azimuth's column.
TEST(RingOrganizerTest, CollidingPointsMoveToFreeCellsInAzimuthOrder) {
  std::vector<Eigen::Vector3f> points;
  std::vector<int> rings;
  // Ring 0: 360 firings, 1 deg apart; the dual returns of firings 100-109 share the
  // firing's azimuth (a second, farther return). Ring 1: the same firings, with a
  // cluster of 8 points within 0.1 deg at 200 deg.
  for (int j = 0; j < 360; ++j) {
    const double az = (-180.0 + j + 0.5) * kDeg;
    points.push_back(FromPolar(az, -0.1, 5.0));
    rings.push_back(0);
    if (j >= 100 && j < 110) {
      points.push_back(FromPolar(az, -0.1, 9.0));
      rings.push_back(0);
    }
    points.push_back(FromPolar(az, 0.1, 6.0));
    rings.push_back(1);
  }
  for (int k = 0; k < 8; ++k) {
    points.push_back(FromPolar((20.0 + 0.0125 * k) * kDeg, 0.1, 7.0 + k));
    rings.push_back(1);
  }
  std::vector<int> cell;
  Result<Scan> r = RingOrganizer({}).Organize(points, rings, &cell);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->height, 2);
  // The fullest ring (ring 0: 370 points) sets the columns, above the 360 of the step.
  EXPECT_EQ(r->width, 370);
  ExpectEveryPointInItsOwnCell(*r, points, rings, cell);
  EXPECT_EQ(r->CountValid(), static_cast<int>(points.size()));
  // Along each row the columns follow the azimuth (the dual returns' azimuths are
  // equal up to float rounding).
  for (int row = 0; row < 2; ++row) {
    // Azimuth past the first column's, as the row starts at the seam.
    const Eigen::Vector3f& first = r->points[r->Index(row, 0)];
    const double start = std::atan2(first.y(), first.x());
    double last = -1;
    for (int c = 0; c < r->width; ++c) {
      const int i = r->Index(row, c);
      if (!r->IsValid(i)) continue;
      double az = std::atan2(r->points[i].y(), r->points[i].x()) - start;
      if (az < -1e-6) az += 2 * M_PI;
      EXPECT_GE(az, last - 1e-6) << "row " << row << " col " << c;
      last = az;
    }
  }
}

TEST(RingOrganizerTest, TooFewColumnsKeepTheNearestPointOfACell) {
  RingOrganizer::Params p;
  p.columns = 1;
  const std::vector<Eigen::Vector3f> points = {{4, 2, 1}, {2, 1, 0.5f}, {8, 4, 2}, {0, 0, 5}};
  std::vector<int> cell;
  Result<Scan> r = RingOrganizer(p).Organize(points, {3, 3, 3, 9}, &cell);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->width, 1);
  ASSERT_EQ(r->height, 2);
  EXPECT_EQ(r->points[0], points[1]);  // ring 3, the lower, nearest point kept
  EXPECT_EQ(r->points[1], points[3]);  // ring 9 straight up
  EXPECT_EQ(cell, (std::vector<int>{0, 0, 0, 1}));
}

// Sparse ids, points without a return and a ring that has none: rows for the rings
// present only; unusable points have no cell.
TEST(RingOrganizerTest, SparseIdsAndMissingReturns) {
  std::vector<Eigen::Vector3f> points;
  std::vector<int> rings;
  const int ids[3] = {700, 3, 42};  // elevations rise 3, 42, 700 below
  const double el[3] = {0.2, -0.3, 0.0};
  for (int j = 0; j < 100; ++j) {
    for (int k = 0; k < 3; ++k) {
      const double az = (j * 3.6 - 179.0) * kDeg;
      points.push_back(j % 10 == 3 ? Eigen::Vector3f::Constant(kNaN) : FromPolar(az, el[k], 5.0));
      rings.push_back(ids[k]);
    }
    points.push_back(Eigen::Vector3f::Zero());  // no return of beam 9
    rings.push_back(9);
  }
  std::vector<int> cell;
  Result<Scan> r = RingOrganizer({}).Organize(points, rings, &cell);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->height, 3);
  EXPECT_EQ(ExpectEveryPointInItsOwnCell(*r, points, rings, cell), (std::vector<int>{3, 42, 700}));
  EXPECT_EQ(r->CountValid(), 270);
}

// A front-facing sensor: the columns span its field of view, not the full turn.
TEST(RingOrganizerTest, LimitedFieldOfViewGetsColumnsOverItsSector) {
  std::vector<Eigen::Vector3f> points;
  std::vector<int> rings;
  for (int b = 0; b < 16; ++b) {
    for (int j = 0; j < 600; ++j) {  // 120 deg at 0.2 deg
      points.push_back(FromPolar((-60.0 + 0.2 * j) * kDeg, (-15.0 + 2.0 * b) * kDeg, 8.0));
      rings.push_back(15 - b);
    }
  }
  std::vector<int> cell;
  Result<Scan> r = RingOrganizer({}).Organize(points, rings, &cell);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->height, 16);
  EXPECT_EQ(r->width, 600);
  ExpectEveryPointInItsOwnCell(*r, points, rings, cell);
  // Point j of each ring lands in column j: the grid is the sensor's own.
  for (size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(cell[i] % r->width, static_cast<int>(i % 600)) << i;
    EXPECT_EQ(cell[i] / r->width, static_cast<int>(i / 600)) << i;
  }
}

// A list in a vehicle frame: measured from the sensor's position, the rings' parallax
// goes away, so ground returns of neighbouring beams keep their beam order.
TEST(RingOrganizerTest, ViewpointMeasuresAnglesFromTheSensor) {
  const double tilt[2] = {0.0, 0.0};
  TwoUnitSweep sweep = MakeTwoUnitSweep(1800, tilt, 0.0);
  const Eigen::Vector3f sensor(1.35f, 0.0f, 1.64f);
  for (Eigen::Vector3f& p : sweep.points) p += sensor;
  RingOrganizer::Params p;
  p.viewpoint = sensor;
  std::vector<int> cell;
  Result<Scan> r = RingOrganizer(p).Organize(sweep.points, sweep.rings, &cell);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->height, 64);
  EXPECT_NEAR(r->width, 1800, 2);  // one column per firing
  const std::vector<int> ring_of_row =
      ExpectEveryPointInItsOwnCell(*r, sweep.points, sweep.rings, cell);
  std::vector<int> by_elevation(64);
  std::iota(by_elevation.begin(), by_elevation.end(), 0);
  std::sort(by_elevation.begin(), by_elevation.end(),
            [&](int a, int b) { return sweep.beam_elevation[a] < sweep.beam_elevation[b]; });
  EXPECT_EQ(ring_of_row, by_elevation);
  // Angles from the origin: every point is still kept, but the near returns crowd
  // ahead of it, so the grid gets more columns (at most twice the firings).
  RingOrganizer::Params origin;
  origin.estimate_viewpoint = false;
  Result<Scan> from_origin = RingOrganizer(origin).Organize(sweep.points, sweep.rings, &cell);
  ASSERT_TRUE(from_origin.ok());
  ExpectEveryPointInItsOwnCell(*from_origin, sweep.points, sweep.rings, cell);
  EXPECT_GT(from_origin->width, 1850);
  EXPECT_LE(from_origin->width, 3602);
  // With no viewpoint given it is found from the rings: the sensor's grid again.
  Result<Scan> found = RingOrganizer({}).Organize(sweep.points, sweep.rings, &cell);
  ASSERT_TRUE(found.ok()) << found.status().ToString();
  EXPECT_EQ(found->width, r->width);
  EXPECT_EQ(ExpectEveryPointInItsOwnCell(*found, sweep.points, sweep.rings, cell), by_elevation);
}

TEST(RingViewpointTest, FindsTheSensorOfAListInAnotherFrame) {
  const double tilt[2] = {0.0, 0.0};
  TwoUnitSweep sweep = MakeTwoUnitSweep(1800, tilt, 0.1);
  const Eigen::Vector3f sensor(1.35f, -0.4f, 1.64f);
  for (Eigen::Vector3f& p : sweep.points) p += sensor;
  Result<RingViewpoint> fit = EstimateRingViewpoint(sweep.points, sweep.rings);
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  EXPECT_TRUE(fit->moved);
  EXPECT_LT((fit->centre - sensor).norm(), 0.02) << fit->centre.transpose();
  EXPECT_LT(fit->spread_at_centre_deg, 0.1 * fit->spread_at_origin_deg);
}

TEST(RingViewpointTest, AListInTheSensorsFrameKeepsTheOrigin) {
  const double tilt[2] = {0.0, 0.0};
  const TwoUnitSweep sweep = MakeTwoUnitSweep(1800, tilt, 0.1);
  Result<RingViewpoint> fit = EstimateRingViewpoint(sweep.points, sweep.rings);
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  EXPECT_FALSE(fit->moved);
  EXPECT_EQ(fit->centre, Eigen::Vector3f::Zero());
}

TEST(RingViewpointTest, TooFewRingsKeepTheOriginAndBadInputIsNamed) {
  const std::vector<Eigen::Vector3f> one_ring = {{5, 0, 1}, {0, 5, 1}, {-5, 0, 1}, {0, -5, 1}};
  Result<RingViewpoint> fit = EstimateRingViewpoint(one_ring, {7, 7, 7, 7});
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  EXPECT_FALSE(fit->moved);
  Result<RingViewpoint> sizes = EstimateRingViewpoint(one_ring, {7, 7});
  EXPECT_EQ(sizes.status().code(), StatusCode::kInvalidArgument);
  RingViewpointParams bad;
  bad.huber_deg = 0;
  Result<RingViewpoint> params = EstimateRingViewpoint(one_ring, {7, 7, 7, 7}, bad);
  EXPECT_EQ(params.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(params.status().message().find("huber_deg"), std::string::npos);
  RingOrganizer::Params organizer;
  organizer.viewpoint_fit.max_spread_ratio = 2;
  const Status named = organizer.Validate();
  EXPECT_EQ(named.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(named.message().find("RingOrganizer.viewpoint_fit.max_spread_ratio"), std::string::npos)
      << named.message();
}

}  // namespace
}  // namespace silhouette
