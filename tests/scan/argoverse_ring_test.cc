// The real Argoverse 2 sweeps (lidar_argoverse2_sample: two stacked 32-beam units,
// beam ids in a .ring sidecar): read as KITTI .bin, organized by beam id. Skipped when
// the data is absent; a failure when it is present but does not load.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "silhouette/scan/organizer.h"
#include "silhouette/scan/readers/scan_reader.h"
#include "silhouette/scan/ring_organizer.h"
#include "silhouette/scan/ring_viewpoint.h"
#include "tests/scan/scan_test_util.h"

namespace silhouette {
namespace {

using testing_util::RowMedianElevation;

const std::string kDir = std::string(SILHOUETTE_SHARED_DATA) + "/lidar_argoverse2_sample/";

// How far crowding moved points from their azimuth's column (reported, not a
// contract): azimuth from `viewpoint` less the column's share of the turn, against its
// circular mean over all points.
void PrintColumnShifts(const char* sweep, const char* what,
                       const std::vector<Eigen::Vector3f>& points, const Scan& scan,
                       const std::vector<int>& cell, const Eigen::Vector3f& viewpoint) {
  auto residual = [&](size_t i) {
    const Eigen::Vector3f q = points[i] - viewpoint;
    return std::atan2(q.y(), q.x()) - 2 * M_PI * (cell[i] % scan.width) / scan.width;
  };
  double sx = 0, sy = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    sx += std::cos(residual(i));
    sy += std::sin(residual(i));
  }
  const double rotation = std::atan2(sy, sx);
  int within1 = 0, within3 = 0;
  double worst = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double d =
        std::abs(std::remainder(residual(i) - rotation, 2 * M_PI)) / (2 * M_PI / scan.width);
    within1 += d <= 1.0;
    within3 += d <= 3.0;
    worst = std::max(worst, d);
  }
  std::printf(
      "[ figures ] %s, %s: %d x %d; column off its azimuth by <= 1: %d, <= 3: %d, "
      "worst %.1f\n",
      sweep, what, scan.width, scan.height, within1, within3, worst);
}

class ArgoverseRingTest : public ::testing::TestWithParam<const char*> {};

TEST_P(ArgoverseRingTest, EveryPointKeptInSixtyFourRowsByRisingElevation) {
  const std::string bin = kDir + GetParam() + ".bin";
  if (!std::filesystem::exists(bin)) GTEST_SKIP() << bin << " absent";
  Result<std::vector<Eigen::Vector3f>> points = ReadKittiBinPoints(bin);
  ASSERT_TRUE(points.ok()) << points.status().ToString();
  Result<std::vector<int>> rings = ReadKittiRings(KittiRingPath(bin));
  ASSERT_TRUE(rings.ok()) << rings.status().ToString();
  ASSERT_EQ(rings->size(), points->size());
  int usable = 0;
  for (const Eigen::Vector3f& p : *points) usable += p.allFinite() && p.squaredNorm() > 0;

  // Through the reader, as the CLI reads it.
  const auto t0 = std::chrono::steady_clock::now();
  Result<Scan> read = ReadKittiBin(bin);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_TRUE(read->Validate().ok());
  EXPECT_EQ(read->height, 64);
  EXPECT_EQ(read->CountValid(), usable);
  EXPECT_EQ(usable, static_cast<int>(points->size()));  // PROVENANCE: no empty returns
  // The rings' centre, found from the points (the sweep is in the vehicle frame): near
  // the upper unit (PROVENANCE.md: about (1.35, 0, 1.64)), the lower one just below it.
  Result<RingViewpoint> centre = EstimateRingViewpoint(*points, *rings);
  ASSERT_TRUE(centre.ok()) << centre.status().ToString();
  EXPECT_TRUE(centre->moved);
  EXPECT_NEAR(centre->centre.x(), 1.35, 0.1);
  EXPECT_NEAR(centre->centre.y(), 0.0, 0.1);
  EXPECT_NEAR(centre->centre.z(), 1.64, 0.15);
  EXPECT_LT(centre->spread_at_centre_deg, 0.25 * centre->spread_at_origin_deg);
  std::printf("[ figures ] %s: ring centre (%.3f, %.3f, %.3f), elevation spread %.3f -> %.3f deg\n",
              GetParam(), centre->centre.x(), centre->centre.y(), centre->centre.z(),
              centre->spread_at_origin_deg, centre->spread_at_centre_deg);
  // Rows rise in elevation seen from there; one column per firing (0.2 deg) within 2 %.
  for (int row = 1; row < read->height; ++row) {
    EXPECT_LE(RowMedianElevation(*read, row - 1, centre->centre),
              RowMedianElevation(*read, row, centre->centre))
        << row;
  }
  EXPECT_NEAR(read->width, 1800, 36);
  // What the elevation-table path made of it (ScanOrganizer, no beam ids).
  Result<Scan> guessed = ScanOrganizer(ScanOrganizer::Params{}).Organize(*points);
  ASSERT_TRUE(guessed.ok()) << guessed.status().ToString();
  std::printf(
      "[ figures ] %s: %zu points; by beam id %d x %d, %d kept (read %.1f ms); "
      "ScanOrganizer %d x %d, %d kept\n",
      GetParam(), points->size(), read->width, read->height, read->CountValid(), ms, guessed->width,
      guessed->height, guessed->CountValid());

  // Cells of the user's point indices: each point its own cell, one beam id per row.
  std::vector<int> cell;
  Result<Scan> scan = RingOrganizer({}).Organize(*points, *rings, &cell);
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  ASSERT_EQ(scan->valid, read->valid);  // the reader's grid (invalid cells hold NaN)
  for (int c = 0; c < scan->size(); ++c) {
    if (scan->IsValid(c)) {
      ASSERT_EQ(scan->points[c], read->points[c]) << c;
    }
  }
  std::vector<int> ring_of_row(scan->height, -1);
  std::set<int> cells;
  for (size_t i = 0; i < points->size(); ++i) {
    ASSERT_GE(cell[i], 0) << i;
    ASSERT_TRUE(cells.insert(cell[i]).second) << "point " << i << " shares a cell";
    ASSERT_EQ(scan->points[cell[i]], (*points)[i]) << i;
    int& r = ring_of_row[cell[i] / scan->width];
    if (r < 0) r = (*rings)[i];
    ASSERT_EQ(r, (*rings)[i]) << "a row mixes beam ids";
  }
  std::set<int> ids(ring_of_row.begin(), ring_of_row.end());
  EXPECT_EQ(ids.size(), 64u);
  EXPECT_EQ(*ids.begin(), 0);
  EXPECT_EQ(*ids.rbegin(), 63);
  PrintColumnShifts(GetParam(), "angles from the fitted centre", *points, *scan, cell,
                    centre->centre);
  // Measured from the origin and from the upper unit (PROVENANCE.md), for comparison.
  RingOrganizer::Params from_origin;
  from_origin.estimate_viewpoint = false;
  Result<Scan> origin_scan = RingOrganizer(from_origin).Organize(*points, *rings, &cell);
  ASSERT_TRUE(origin_scan.ok()) << origin_scan.status().ToString();
  EXPECT_EQ(origin_scan->CountValid(), usable);
  EXPECT_GT(origin_scan->width, read->width);  // the crowded near returns
  PrintColumnShifts(GetParam(), "angles from the origin", *points, *origin_scan, cell, {0, 0, 0});
  RingOrganizer::Params from_sensor;
  from_sensor.viewpoint = Eigen::Vector3f(1.35f, 0.0f, 1.64f);
  Result<Scan> sensor_scan = RingOrganizer(from_sensor).Organize(*points, *rings, &cell);
  ASSERT_TRUE(sensor_scan.ok()) << sensor_scan.status().ToString();
  EXPECT_EQ(sensor_scan->CountValid(), usable);
  PrintColumnShifts(GetParam(), "angles from the upper unit", *points, *sensor_scan, cell,
                    from_sensor.viewpoint);
}

INSTANTIATE_TEST_SUITE_P(BothSweeps, ArgoverseRingTest,
                         ::testing::Values("315966265259836000", "315966265360032000"));

}  // namespace
}  // namespace silhouette
