#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "silhouette/scan/readers/scan_reader.h"
#include "tests/scan/scan_test_util.h"

namespace silhouette {
namespace {

using testing_util::kDeg;
using testing_util::ReadBytes;
using testing_util::RowsRise;
using testing_util::TempDir;
using testing_util::WriteBytes;

const std::string kData = std::string(SILHOUETTE_SHARED_DATA) + "/lidar_3dtk_example_scans/";

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// 3DTK's documented axis map, written out independently of the reader.
Eigen::Vector3d Rep103FromCm(double x, double y, double z) {
  return Eigen::Vector3d(z, -x, y) / 100.0;
}

Scan RisingGrid(int w, int h) {
  Scan s;
  s.width = w;
  s.height = h;
  std::vector<Eigen::Vector3f> pts = testing_util::MakePitchingScan(w, h, -30, 45);
  s.points = pts;
  s.valid.assign(pts.size(), 1);
  for (size_t i = 5; i < pts.size(); i += 13) {
    s.valid[i] = 0;
    s.points[i] = Eigen::Vector3f::Constant(std::nanf(""));
  }
  return s;
}

TEST(ThreeDtkReaderTest, RoundTripsThroughWriter) {
  TempDir dir;
  Scan s = RisingGrid(61, 20);
  s.pose.position = Eigen::Vector3d(1.5, -0.25, 0.75);
  s.pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) *
                                          Eigen::AngleAxisd(-0.1, Eigen::Vector3d::UnitY()) *
                                          Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()));
  const std::string path = dir.File("scan007.3d");
  ASSERT_TRUE(Write3dtk(s, path).ok());
  EXPECT_TRUE(std::filesystem::exists(dir.File("scan007.pose")));
  Result<Scan> r = Read3dtk(path);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->width, s.width);
  ASSERT_EQ(r->height, s.height);
  EXPECT_EQ(r->valid, s.valid);
  for (int i = 0; i < s.size(); ++i) {
    if (s.IsValid(i)) {
      ASSERT_LT((r->points[i] - s.points[i]).norm(), 1e-5) << i;
    }
  }
  EXPECT_LT((r->pose.position - s.pose.position).norm(), 1e-9);
  EXPECT_LT(r->pose.orientation.angularDistance(s.pose.orientation), 1e-9);
  EXPECT_TRUE(r->Validate().ok());
}

TEST(ThreeDtkReaderTest, HeaderGridAxesAndInvalidReadings) {
  TempDir dir;
  // 3 x 2, written top line first (y up in 3DTK), with a reflectance column, CRLF,
  // a (0,0,0) "no point" and a max-range reading.
  const std::string text =
      "3 x 2\r\n"
      "-100 300 1000 0.5\r\n"
      "0 0 0 0.1\r\n"
      "100 300 1000 0.7\r\n"
      "-100 -50 1000\r\n"
      "0 -50 3276.5\r\n"
      "100 -50 1000 0.2\r\n";
  const std::string path = dir.File("a.3d");
  WriteBytes(path, text);
  Result<Scan> r = Read3dtk(path);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->width, 3);
  ASSERT_EQ(r->height, 2);
  // Rows flipped so that row 0 (the file's second line of points) is the lower one.
  EXPECT_EQ(r->valid, (std::vector<uint8_t>{1, 0, 1, 1, 0, 1}));
  EXPECT_LT((r->points[0].cast<double>() - Rep103FromCm(-100, -50, 1000)).norm(), 1e-6);
  EXPECT_LT((r->points[5].cast<double>() - Rep103FromCm(100, 300, 1000)).norm(), 1e-6);
  EXPECT_EQ(r->pose.position, Eigen::Vector3d::Zero());  // no .pose file
}

TEST(ThreeDtkReaderTest, PoseFollowsThreeDtkEulerMatrix) {
  TempDir dir;
  WriteBytes(dir.File("p.3d"), "1 x 1\n30 -20 500\n");
  const double t[3] = {120, -35, 410}, deg[3] = {12, 75, -33};
  WriteBytes(dir.File("p.pose"), "120 -35 410\n12 75 -33\n");
  Result<Scan> r = Read3dtk(dir.File("p.3d"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  // 3DTK's EulerToMatrix4 (column-major m[0..10]), applied in 3DTK's frame.
  const double sx = std::sin(deg[0] * kDeg), cx = std::cos(deg[0] * kDeg);
  const double sy = std::sin(deg[1] * kDeg), cy = std::cos(deg[1] * kDeg);
  const double sz = std::sin(deg[2] * kDeg), cz = std::cos(deg[2] * kDeg);
  const double m[9] = {cy * cz,
                       sx * sy * cz + cx * sz,
                       -cx * sy * cz + sx * sz,
                       -cy * sz,
                       -sx * sy * sz + cx * cz,
                       cx * sy * sz + sx * cz,
                       sy,
                       -sx * cy,
                       cx * cy};
  const double p[3] = {30, -20, 500};
  double w[3];
  for (int i = 0; i < 3; ++i) w[i] = m[i] * p[0] + m[3 + i] * p[1] + m[6 + i] * p[2] + t[i];
  const Eigen::Vector3d expected = Rep103FromCm(w[0], w[1], w[2]);
  const Eigen::Vector3d got = r->pose.ToIsometry() * r->points[0].cast<double>();
  EXPECT_LT((got - expected).norm(), 1e-6) << got.transpose() << " vs " << expected.transpose();
}

TEST(ThreeDtkReaderTest, HeaderlessFileIsOrganized) {
  TempDir dir;
  const int kW = 91, kH = 30;
  std::vector<Eigen::Vector3f> pts = testing_util::MakePitchingScan(kW, kH, -40, 50);
  std::string text;
  for (const Eigen::Vector3f& q : pts) {
    char line[96];
    std::snprintf(line, sizeof(line), "%.9g %.9g %.9g\n", -q.y() * 100.0, q.z() * 100.0,
                  q.x() * 100.0);
    text += line;
  }
  WriteBytes(dir.File("h.3d"), text);
  Result<Scan> r = Read3dtk(dir.File("h.3d"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->width, kW);
  EXPECT_EQ(r->height, kH);
  EXPECT_EQ(r->CountValid(), kW * kH);
  EXPECT_LT((r->points[r->Index(kH - 1, 7)] - pts[(kH - 1) * kW + 7]).norm(), 1e-5);
}

TEST(ThreeDtkReaderTest, MalformedFilesNameFileAndLine) {
  TempDir dir;
  struct Case {
    std::string text, expect;
    StatusCode code;
  };
  const Case cases[] = {
      {"1 2 3\n4 5 6\n7 abc 9\n", ": line 3: non-numeric token 'abc'",
       StatusCode::kInvalidArgument},
      {"1 2 3\n4 5\n", ": line 2: expected 'x y z', got 2", StatusCode::kInvalidArgument},
      {"2 x 2\n1 2 3\n4 5 6\n7 8 9\n", "truncated", StatusCode::kDataLoss},
      {"1 x 1\n1 2 3\n4 5 6\n", "point count mismatch", StatusCode::kInvalidArgument},
      {"100000 x 100000\n1 2 3\n", ": line 1: bad header", StatusCode::kInvalidArgument},
      {"0 x 5\n1 2 3\n", ": line 1: bad header", StatusCode::kInvalidArgument},
      {"", "no points", StatusCode::kInvalidArgument},
  };
  int k = 0;
  for (const Case& c : cases) {
    const std::string path = dir.File("bad" + std::to_string(k++) + ".3d");
    WriteBytes(path, c.text);
    Result<Scan> r = Read3dtk(path);
    ASSERT_FALSE(r.ok()) << c.text;
    EXPECT_EQ(r.status().code(), c.code) << r.status().ToString();
    EXPECT_TRUE(Contains(r.status().message(), path)) << r.status().message();
    EXPECT_TRUE(Contains(r.status().message(), c.expect)) << r.status().message();
  }
  WriteBytes(dir.File("ok.3d"), "1 x 1\n1 2 3\n");
  WriteBytes(dir.File("ok.pose"), "0 0 0\n1 2 x\n");
  Result<Scan> r = Read3dtk(dir.File("ok.3d"));
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(Contains(r.status().message(), dir.File("ok.pose") + ": line 2"))
      << r.status().message();
  WriteBytes(dir.File("ok.pose"), "0 0 0\n1 2\n");
  EXPECT_TRUE(Contains(Read3dtk(dir.File("ok.3d")).status().message(), "expected 6 numbers"));
  EXPECT_EQ(Read3dtk(dir.File("missing.3d")).status().code(), StatusCode::kNotFound);
}

// The three 3DTK example scans: every line is a point; max-range readings are invalid.
TEST(ThreeDtkReaderTest, RealExampleScans) {
  for (const char* name : {"scan000", "scan001", "scan002"}) {
    SCOPED_TRACE(name);
    const std::string path = kData + name + ".3d";
    // Independent plain parse of the file.
    std::istringstream in(ReadBytes(path));
    std::vector<Eigen::Vector3d> cm;
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      double x, y, z;
      if (ls >> x >> y >> z) cm.emplace_back(x, y, z);
    }
    ASSERT_GT(cm.size(), 1000u);
    int invalid = 0;
    for (const Eigen::Vector3d& p : cm) invalid += p.norm() >= kThreeDtkMaxRangeCm || p.norm() == 0;

    const auto t0 = std::chrono::steady_clock::now();
    Result<Scan> r = Read3dtk(path);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    std::printf("[ timing ] Read3dtk %s: %d x %d, %d valid, %.1f ms\n", name, r->width, r->height,
                r->CountValid(), ms);
    // The example scans are equal-length sweeps: the grid is the file, line by line.
    ASSERT_EQ(static_cast<size_t>(r->size()), cm.size());
    EXPECT_EQ(r->CountValid(), static_cast<int>(cm.size()) - invalid);
    EXPECT_GT(r->width, 1);
    EXPECT_GT(r->height, 1);
    for (int i = 0; i < r->size(); i += 97) {
      const Eigen::Vector3d& p = cm[i];
      if (!r->IsValid(i)) continue;
      ASSERT_LT((r->points[i].cast<double>() - Rep103FromCm(p.x(), p.y(), p.z())).norm(), 1e-5);
    }
    for (int i = 0; i < r->size(); ++i) {
      if (r->IsValid(i)) {
        ASSERT_LT(r->points[i].norm(), kThreeDtkMaxRangeCm / 100.0);
      }
    }
    EXPECT_TRUE(RowsRise(*r));
    EXPECT_TRUE(r->Validate().ok());

    std::istringstream pose(ReadBytes(kData + name + ".pose"));
    double v[6];
    for (double& x : v) ASSERT_TRUE(pose >> x);
    EXPECT_LT((r->pose.position - Rep103FromCm(v[0], v[1], v[2])).norm(), 1e-9);
  }
}

}  // namespace
}  // namespace silhouette
