// ScanFromProto on unorganized clouds with a `ring` field (the Velodyne and Ouster
// drivers' PointCloud2): organized by beam id, wire indices mapped to cells, also for
// the point indices that mark a training example (server/grpc/request_convert.h, resolved
// by server/core/example_marking.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "proto/convert.h"
#include "server/core/example_marking.h"
#include "server/grpc/request_convert.h"
#include "silhouette/scan/ring_organizer.h"
#include "tests/scan/scan_test_util.h"

namespace silhouette {
namespace {

using testing_util::MakeTwoUnitSweep;
using testing_util::TwoUnitSweep;
using v1::PointField;

void AddField(v1::PointCloud* c, const std::string& name, uint32_t offset,
              PointField::DataType type) {
  PointField* f = c->add_fields();
  f->set_name(name);
  f->set_offset(offset);
  f->set_datatype(type);
  f->set_count(1);
}

// x y z intensity (FLOAT32) and ring (UINT16) in 20-byte points, as the Velodyne
// driver packs them (18 bytes of fields, 2 of padding).
v1::PointCloud VelodyneCloud(const std::vector<Eigen::Vector3f>& points,
                             const std::vector<int>& rings, uint32_t height = 1) {
  v1::PointCloud c;
  c.set_height(height);
  c.set_width(static_cast<uint32_t>(points.size() / height));
  AddField(&c, "x", 0, PointField::FLOAT32);
  AddField(&c, "y", 4, PointField::FLOAT32);
  AddField(&c, "z", 8, PointField::FLOAT32);
  AddField(&c, "intensity", 12, PointField::FLOAT32);
  AddField(&c, "ring", 16, PointField::UINT16);
  c.set_point_step(20);
  c.set_row_step(20 * c.width());
  std::string data(20 * points.size(), '\0');
  for (size_t i = 0; i < points.size(); ++i) {
    std::memcpy(&data[20 * i], points[i].data(), 12);
    const uint16_t r = static_cast<uint16_t>(rings[i]);
    std::memcpy(&data[20 * i + 16], &r, 2);
  }
  c.set_data(data);
  return c;
}

TEST(ConvertRingTest, UnorganizedCloudWithRingIsOrganizedByIt) {
  const double tilt[2] = {3.0, -2.0};
  TwoUnitSweep s = MakeTwoUnitSweep(360, tilt, 0.05);
  // Drivers write "no return" as NaN or (0,0,0).
  s.points[5] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  s.points[9] = Eigen::Vector3f::Zero();
  Result<ScanFromWire> r = ScanFromProto(VelodyneCloud(s.points, s.rings), ConvertLimits{});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->scan.height, 64);
  EXPECT_EQ(r->wire_points, static_cast<int64_t>(s.points.size()));
  EXPECT_EQ(r->scan.CountValid(), static_cast<int>(s.points.size()) - 2);
  std::vector<int> cell;
  Result<Scan> want = RingOrganizer({}).Organize(s.points, s.rings, &cell);
  ASSERT_TRUE(want.ok());
  EXPECT_EQ(r->scan.width, want->width);
  EXPECT_EQ(r->scan.valid, want->valid);
  std::set<int64_t> cells;
  for (int64_t i = 0; i < r->wire_points; ++i) {
    const int64_t c = r->WireToScanIndex(i);
    ASSERT_EQ(c, cell[i]) << i;
    if (i == 5 || i == 9) {
      EXPECT_EQ(c, -1);
      continue;
    }
    ASSERT_TRUE(cells.insert(c).second);
    EXPECT_EQ(r->scan.points[c], s.points[i]);
  }
  EXPECT_TRUE(r->scan.Validate().ok());
}

// A training example marked by point indices into the list as sent: the marks land on
// those points' cells; a point without a return marks nothing; an index past the list
// is refused against the list's size, not the grid's.
TEST(ConvertRingTest, ExampleIndicesMarkTheirCells) {
  const double tilt[2] = {0.0, 0.0};
  TwoUnitSweep s = MakeTwoUnitSweep(360, tilt, 0.0);
  s.points[7] = Eigen::Vector3f::Zero();
  v1::AddExamplesRequest req;
  v1::ScanExample* ex = req.add_examples()->mutable_scan();
  *ex->mutable_scan() = VelodyneCloud(s.points, s.rings);
  const std::vector<int64_t> marked = {3, 7, 100, 5000};
  for (int64_t i : marked) ex->mutable_indices()->add_indices(i);
  const Segmenter segmenter(Segmenter::Params{});
  Result<std::vector<ServiceCore::Example>> r = ExamplesFromProto(req, ConvertLimits{});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->size(), 1u);
  const ServiceCore::Example& e = (*r)[0];
  std::vector<int> cell;
  ASSERT_TRUE(RingOrganizer({}).Organize(s.points, s.rings, &cell).ok());
  EXPECT_EQ(e.cell_of_point, cell);
  Result<std::vector<uint8_t>> got =
      MarkCells(e.scan, e.cell_of_point, e.marking, segmenter, "examples[0].scan");
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  std::vector<uint8_t> want(e.scan.size(), 0);
  for (int64_t i : marked) {
    if (cell[i] >= 0) want[cell[i]] = 1;
  }
  EXPECT_EQ(*got, want);
  EXPECT_EQ(std::count(got->begin(), got->end(), 1), 3);

  // The grid has more cells than the list has points: the list's size is the bound.
  ASSERT_GT(e.scan.size(), static_cast<int>(s.points.size()));
  MarkedIndices past = std::get<MarkedIndices>(e.marking);
  past.indices.push_back(static_cast<int64_t>(s.points.size()));
  got = MarkCells(e.scan, e.cell_of_point, past, segmenter, "examples[0].scan");
  EXPECT_EQ(got.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(got.status().message().find("examples[0].scan.indices: index " +
                                        std::to_string(s.points.size()) + " outside the scan's " +
                                        std::to_string(s.points.size()) + " points"),
            std::string::npos)
      << got.status().message();
}

TEST(ConvertRingTest, OrganizedCloudKeepsItsGrid) {
  const std::vector<Eigen::Vector3f> points = {
      {2, 0, -0.2f}, {2, 0.1f, -0.2f}, {2, 0, 0.2f}, {2, 0.1f, 0.2f}};
  Result<ScanFromWire> r = ScanFromProto(VelodyneCloud(points, {0, 0, 1, 1}, 2), ConvertLimits{});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->scan.width, 2);
  EXPECT_EQ(r->scan.height, 2);
  EXPECT_TRUE(r->cell_of_wire.empty());
  EXPECT_EQ(r->WireToScanIndex(3), 3);
}

TEST(ConvertRingTest, BadRingIsInvalidArgumentNamingTheField) {
  const std::vector<Eigen::Vector3f> points = {{2, 0, 0}, {0, 2, 0}};
  v1::PointCloud c = VelodyneCloud(points, {0, 1});
  c.mutable_fields(4)->set_datatype(PointField::FLOAT32);
  Result<ScanFromWire> r = ScanFromProto(c, ConvertLimits{});
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("scan.fields[4]: field 'ring' must be an integer type"),
            std::string::npos)
      << r.status().message();

  c = VelodyneCloud(points, {0, 1});
  c.mutable_fields(4)->set_offset(19);  // 2 bytes from 19 pass the 20-byte point
  r = ScanFromProto(c, ConvertLimits{});
  EXPECT_NE(r.status().message().find("scan.fields[4].offset"), std::string::npos)
      << r.status().message();

  c = VelodyneCloud(points, {0, 1});
  c.mutable_fields(4)->set_datatype(PointField::INT8);
  std::string data = c.data();
  data[20 + 16] = static_cast<char>(-3);
  c.set_data(data);
  r = ScanFromProto(c, ConvertLimits{});
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("scan.data: point 1 has ring -3 outside [0, 65535]"),
            std::string::npos)
      << r.status().message();
}

}  // namespace
}  // namespace silhouette
