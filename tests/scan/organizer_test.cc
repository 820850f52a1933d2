#include "silhouette/scan/organizer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "tests/scan/scan_test_util.h"

namespace silhouette {
namespace {

using testing_util::FromPolar;
using testing_util::kDeg;
using testing_util::MakePitchingScan;
using testing_util::MakeRingCloud;
using testing_util::RowsRise;

const float kNaN = std::numeric_limits<float>::quiet_NaN();

TEST(ScanOrganizerParamsTest, ValidateNamesBadField) {
  EXPECT_TRUE(ScanOrganizer::Params{}.Validate().ok());
  ScanOrganizer::Params p;
  p.columns = -1;
  Status s = p.Validate();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("columns"), std::string::npos) << s.message();
  p = {};
  p.rows = -3;
  EXPECT_NE(p.Validate().message().find("rows"), std::string::npos);
  p = {};
  p.columns = 1 << 13;
  p.rows = 1 << 13;  // 2^26 cells > kMaxGridCells
  EXPECT_FALSE(p.Validate().ok());
  // Organize refuses bad params instead of allocating.
  EXPECT_FALSE(ScanOrganizer(p).Organize({Eigen::Vector3f(1, 0, 0)}).ok());
}

TEST(ScanOrganizerTest, NoUsablePointIsAnError) {
  ScanOrganizer org({});
  EXPECT_EQ(org.Organize({}).status().code(), StatusCode::kInvalidArgument);
  Result<Scan> r = org.Organize({Eigen::Vector3f::Constant(kNaN), Eigen::Vector3f::Zero()});
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
}

TEST(ScanOrganizerTest, NearestPointWinsItsCell) {
  ScanOrganizer::Params p;
  p.columns = 1;
  p.rows = 1;
  const Eigen::Vector3f far(4, 2, 1), near(2, 1, 0.5f);  // same direction
  Result<Scan> r = ScanOrganizer(p).Organize({far, near, far * 2});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->size(), 1);
  EXPECT_TRUE(r->IsValid(0));
  EXPECT_EQ(r->points[0], near);
}

TEST(ScanOrganizerTest, ExplicitGridBinsByAzimuthAndRisingElevation) {
  // A 10 x 6 grid of directions, shuffled: explicit sizes put each in its own cell.
  std::vector<Eigen::Vector3f> pts;
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 10; ++c)
      pts.push_back(FromPolar((-40 + 8.0 * c) * kDeg, (-10 + 4.0 * r) * kDeg, 3.0 + c));
  }
  std::mt19937 rng(7);
  std::shuffle(pts.begin(), pts.end(), rng);
  ScanOrganizer::Params p;
  p.columns = 10;
  p.rows = 6;
  Result<Scan> s = ScanOrganizer(p).Organize(pts);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->CountValid(), 60);
  EXPECT_TRUE(s->Validate().ok());
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 10; ++c) {
      const Eigen::Vector3f& q = s->points[s->Index(r, c)];
      EXPECT_NEAR(std::atan2(q.y(), q.x()), (-40 + 8.0 * c) * kDeg, 1e-4) << r << "," << c;
      EXPECT_NEAR(std::atan2(q.z(), std::hypot(q.x(), q.y())), (-10 + 4.0 * r) * kDeg, 1e-4);
    }
  }
}

TEST(ScanOrganizerTest, AzimuthRangeWrapsAroundTheBack) {
  // Points only behind the scanner (azimuth 150..210 deg): the grid spans 60 deg, not 360.
  std::vector<Eigen::Vector3f> pts;
  for (int c = 0; c < 7; ++c) pts.push_back(FromPolar((150 + 10.0 * c) * kDeg, 0.0, 5.0));
  ScanOrganizer::Params p;
  p.columns = 7;
  p.rows = 1;
  Result<Scan> s = ScanOrganizer(p).Organize(pts);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->CountValid(), 7);  // one per column: none collided
}

TEST(ScanOrganizerTest, RingCloudGivesOneRowPerRing) {
  // KITTI-like: 64 rings, +2..-24.8 deg, 2000 points per revolution.
  const int kRings = 64, kPerRing = 2000;
  testing_util::RingCloud cloud = MakeRingCloud(kRings, kPerRing, 2.0, -24.8);
  // Some returns missing (sky, absorbing surfaces), as in real data.
  for (size_t i = 0; i < cloud.points.size(); i += 7)
    cloud.points[i] = Eigen::Vector3f::Constant(kNaN);
  Result<Scan> s = ScanOrganizer({}).Organize(cloud.points);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->height, kRings);
  EXPECT_NEAR(s->width, kPerRing, kPerRing * 0.02);
  // Rings were written top first; rows rise, and each row holds exactly one ring.
  std::vector<double> sorted = cloud.ring_elevation;
  std::sort(sorted.begin(), sorted.end());
  for (int r = 0; r < kRings; ++r) {
    for (int c = 0; c < s->width; ++c) {
      const int i = s->Index(r, c);
      if (!s->IsValid(i)) continue;
      const Eigen::Vector3f& q = s->points[i];
      ASSERT_NEAR(std::atan2(q.z(), std::hypot(q.x(), q.y())), sorted[r], 1e-4) << r;
    }
  }
  int usable = 0;
  for (const auto& p : cloud.points) usable += p.allFinite();
  EXPECT_GE(s->CountValid(), usable * 0.98);  // hardly any collisions
  EXPECT_TRUE(s->Validate().ok());
}

TEST(ScanOrganizerTest, ShuffledCloudFallsBackToSquareCells) {
  testing_util::RingCloud cloud = MakeRingCloud(16, 400, 10.0, -20.0);
  std::mt19937 rng(3);
  std::shuffle(cloud.points.begin(), cloud.points.end(), rng);
  Result<Scan> s = ScanOrganizer({}).Organize(cloud.points);
  ASSERT_TRUE(s.ok());
  const double n = static_cast<double>(cloud.points.size());
  // About one point per cell, aspect of the extent (360 x 30 deg).
  EXPECT_GT(s->size(), n / 2);
  EXPECT_LT(s->size(), n * 2);
  EXPECT_GT(s->width, s->height * 4);
  EXPECT_TRUE(s->Validate().ok());
  // Row order still rises.
  EXPECT_TRUE(RowsRise(*s));
}

TEST(ScanOrganizerTest, EqualSweepsAreKeptAsWritten) {
  // Pitching line scanner, lines written from the top down (so the grid must flip),
  // with missing returns kept as NaN placeholders.
  const int kW = 181, kH = 40;
  std::vector<Eigen::Vector3f> pts = MakePitchingScan(kW, kH, 50.0, -40.0);
  std::vector<Eigen::Vector3f> truth = pts;
  for (size_t i = 3; i < pts.size(); i += 11) pts[i] = Eigen::Vector3f::Constant(kNaN);
  Result<Scan> s = ScanOrganizer({}).Organize(pts);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->width, kW);
  ASSERT_EQ(s->height, kH);
  for (int r = 0; r < kH; ++r) {
    for (int c = 0; c < kW; ++c) {
      const size_t src = static_cast<size_t>(kH - 1 - r) * kW + c;  // flipped rows
      const int i = s->Index(r, c);
      ASSERT_EQ(s->IsValid(i), pts[src].allFinite()) << r << "," << c;
      if (s->IsValid(i)) {
        ASSERT_EQ(s->points[i], truth[src]);
      }
    }
  }
  EXPECT_TRUE(RowsRise(*s));
}

TEST(ScanOrganizerTest, VerticalSweepsBecomeColumns) {
  // Yawing scanner: each sweep runs bottom to top at one azimuth.
  const int kSweeps = 30, kAlong = 50;
  std::vector<Eigen::Vector3f> pts;
  for (int s = 0; s < kSweeps; ++s) {
    for (int k = 0; k < kAlong; ++k) {
      const double az = (-60 + 4.0 * s) * kDeg, el = (-45 + 1.5 * k) * kDeg;
      pts.push_back(FromPolar(az, el, testing_util::SceneRange(az, el)));
    }
  }
  Result<Scan> s = ScanOrganizer({}).Organize(pts);
  ASSERT_TRUE(s.ok());
  ASSERT_EQ(s->width, kSweeps);
  ASSERT_EQ(s->height, kAlong);
  for (int r = 0; r < kAlong; ++r) {
    for (int c = 0; c < kSweeps; ++c) ASSERT_EQ(s->points[s->Index(r, c)], pts[c * kAlong + r]);
  }
}

TEST(OrientRowsUpwardTest, FlipsTopFirstGridOnly) {
  Scan s;
  s.width = 3;
  s.height = 4;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 3; ++c) {
      s.points.push_back(FromPolar(c * 10 * kDeg, (30 - 10.0 * r) * kDeg, 2.0));  // row 0 top
      s.valid.push_back(1);
    }
  }
  s.valid[1] = 0;
  s.points[1] = Eigen::Vector3f::Constant(kNaN);
  const Scan before = s;
  EXPECT_TRUE(OrientRowsUpward(s));
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(s.valid[s.Index(r, c)], before.valid[before.Index(3 - r, c)]);
      if (s.valid[s.Index(r, c)]) {
        EXPECT_EQ(s.points[s.Index(r, c)], before.points[before.Index(3 - r, c)]);
      }
    }
  }
  EXPECT_FALSE(OrientRowsUpward(s));  // already upright: untouched
  EXPECT_TRUE(RowsRise(s));
  Scan bad;
  bad.width = 2;
  bad.height = 2;  // no points: must not crash
  EXPECT_FALSE(OrientRowsUpward(bad));
}

// A 4 x 3 camera-style grid: optical frame (z forward, x right, y down), row 0 on top.
Scan OpticalGrid() {
  Scan s;
  s.width = 4;
  s.height = 3;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      s.points.emplace_back(-0.3f + 0.2f * c, -0.2f + 0.2f * r, 2.0f + 0.1f * c);
      s.valid.push_back(1);
    }
  }
  return s;
}

// p' = (z, -x, -y) cell by cell; row 0 was the top (smallest y = highest), so it is
// now the last row.
void ExpectRep103Axes(const Scan& optical, const Scan& rep) {
  ASSERT_EQ(rep.width, optical.width);
  ASSERT_EQ(rep.height, optical.height);
  for (int r = 0; r < rep.height; ++r) {
    for (int c = 0; c < rep.width; ++c) {
      const Eigen::Vector3f& o = optical.points[optical.Index(rep.height - 1 - r, c)];
      const Eigen::Vector3f& p = rep.points[rep.Index(r, c)];
      EXPECT_FLOAT_EQ(p.x(), o.z()) << r << "," << c;
      EXPECT_FLOAT_EQ(p.y(), -o.x()) << r << "," << c;
      EXPECT_FLOAT_EQ(p.z(), -o.y()) << r << "," << c;
    }
  }
  EXPECT_TRUE(RowsRise(rep));
}

TEST(ConvertOpticalToRep103Test, IdentityPoseStaysIdentity) {
  // No pose known (PCD's default VIEWPOINT): the REP-103 sensor frame is level, so the
  // floor labeller's levelling leaves the points as they are; composing would give a
  // 90 deg rotation and tilt the cloud.
  const Scan optical = OpticalGrid();
  const Scan rep = ConvertOpticalToRep103(optical);
  ExpectRep103Axes(optical, rep);
  EXPECT_LT(rep.pose.orientation.angularDistance(Eigen::Quaterniond::Identity()), 1e-12);
  EXPECT_EQ(rep.pose.position, Eigen::Vector3d::Zero());
  EXPECT_TRUE(rep.Validate().ok());

  // w = -1 is the same rotation; a known position alone is kept.
  Scan moved = OpticalGrid();
  moved.pose.orientation = Eigen::Quaterniond(-1, 0, 0, 0);
  moved.pose.position = Eigen::Vector3d(1, 2, 3);
  const Scan rep_moved = ConvertOpticalToRep103(moved);
  ExpectRep103Axes(moved, rep_moved);
  EXPECT_LT(rep_moved.pose.orientation.angularDistance(Eigen::Quaterniond::Identity()), 1e-12);
  EXPECT_EQ(rep_moved.pose.position, Eigen::Vector3d(1, 2, 3));
  // World z is the sensor's up.
  const Eigen::Vector3d up = rep_moved.pose.ToIsometry().linear() * Eigen::Vector3d::UnitZ();
  EXPECT_LT((up - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
}

TEST(ConvertOpticalToRep103Test, KnownPoseKeepsWorldPoints) {
  Scan s = OpticalGrid();
  s.pose.position = Eigen::Vector3d(1, 2, 3);
  s.pose.orientation =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 0.5).normalized()));
  const Scan optical = s;
  const Scan rep = ConvertOpticalToRep103(s);
  ExpectRep103Axes(optical, rep);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector3f& o = optical.points[optical.Index(2 - r, c)];
      const Eigen::Vector3f& p = rep.points[rep.Index(r, c)];
      const Eigen::Vector3d w_opt = optical.pose.ToIsometry() * o.cast<double>();
      const Eigen::Vector3d w_rep = rep.pose.ToIsometry() * p.cast<double>();
      EXPECT_LT((w_opt - w_rep).norm(), 1e-6) << r << "," << c;
    }
  }
  EXPECT_EQ(rep.pose.position, optical.pose.position);

  // A camera mounted in a REP-103 world, looking along world x with its top up
  // (world_from_optical = the axis change itself): the converted scan is level.
  Scan mounted = OpticalGrid();
  Eigen::Matrix3d world_from_optical;
  world_from_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  mounted.pose.orientation = Eigen::Quaterniond(world_from_optical);
  const Scan level = ConvertOpticalToRep103(mounted);
  EXPECT_LT(level.pose.orientation.angularDistance(Eigen::Quaterniond::Identity()), 1e-9);
}

TEST(ConvertOpticalToRep103Test, ReversedRowsRemapCells) {
  // OpticalGrid stores its top row first: the conversion reverses the rows, and cell
  // indices into the optical grid follow.
  const Scan optical = OpticalGrid();
  std::vector<int> cells(static_cast<size_t>(optical.size()));
  for (size_t i = 0; i < cells.size(); ++i) cells[i] = static_cast<int>(i);
  cells[1] = -1;
  const Scan rep = ConvertOpticalToRep103(optical, &cells);
  EXPECT_EQ(cells[1], -1);
  for (int i = 0; i < optical.size(); ++i) {
    if (i == 1) continue;
    const Eigen::Vector3f& o = optical.points[i];
    EXPECT_EQ(cells[i], (2 - i / 4) * 4 + i % 4) << i;
    EXPECT_EQ(rep.points[cells[i]], Eigen::Vector3f(o.z(), -o.x(), -o.y())) << i;
  }
}

TEST(ConvertOpticalToRep103Test, InvalidOrientationStaysInvalid) {
  Scan s = OpticalGrid();
  s.pose.orientation = Eigen::Quaterniond(kNaN, 0, 0, 0);
  EXPECT_FALSE(ConvertOpticalToRep103(s).Validate().ok());
  s.pose.orientation = Eigen::Quaterniond(0, 0, 0, 0);
  EXPECT_FALSE(ConvertOpticalToRep103(s).Validate().ok());
}

// cell_of_point: -1 for unusable points; else a valid cell holding the point or a nearer
// one binned there; every valid cell holds one of the points binned into it.
void ExpectCellsOfPoints(const std::vector<Eigen::Vector3f>& pts, const std::string& what) {
  std::vector<int> cell_of;
  Result<Scan> s = ScanOrganizer({}).Organize(pts, &cell_of);
  ASSERT_TRUE(s.ok()) << what;
  ASSERT_EQ(cell_of.size(), pts.size()) << what;
  std::vector<int> held(s->size(), 0);
  for (size_t i = 0; i < pts.size(); ++i) {
    if (!pts[i].allFinite() || pts[i].squaredNorm() == 0) {
      EXPECT_EQ(cell_of[i], -1) << what << " " << i;
      continue;
    }
    const int c = cell_of[i];
    ASSERT_GE(c, 0) << what << " " << i;
    ASSERT_LT(c, s->size()) << what;
    ASSERT_TRUE(s->IsValid(c)) << what << " " << i;
    EXPECT_LE(s->points[c].squaredNorm(), pts[i].squaredNorm()) << what << " " << i;
    held[c] += s->points[c] == pts[i];
  }
  for (int c = 0; c < s->size(); ++c) {
    if (s->IsValid(c)) {
      EXPECT_GE(held[c], 1) << what << " cell " << c;
    }
  }
}

TEST(ScanOrganizerTest, ReportsEachPointsCell) {
  testing_util::RingCloud rings = MakeRingCloud(64, 2000, 2.0, -24.8);
  for (size_t i = 0; i < rings.points.size(); i += 7) rings.points[i].setConstant(kNaN);
  ExpectCellsOfPoints(rings.points, "rings");
  std::vector<Eigen::Vector3f> sweeps = MakePitchingScan(181, 40, 50.0, -40.0);  // flipped
  for (size_t i = 3; i < sweeps.size(); i += 11) sweeps[i] = Eigen::Vector3f::Zero();
  ExpectCellsOfPoints(sweeps, "sweeps");
  testing_util::RingCloud shuffled = MakeRingCloud(16, 400, 10.0, -20.0);
  std::mt19937 rng(5);
  std::shuffle(shuffled.points.begin(), shuffled.points.end(), rng);
  ExpectCellsOfPoints(shuffled.points, "shuffled");
}

}  // namespace
}  // namespace silhouette
