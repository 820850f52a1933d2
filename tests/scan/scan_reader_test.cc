#include "silhouette/scan/readers/scan_reader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>

#include "silhouette/scan/ring_organizer.h"
#include "tests/scan/scan_test_util.h"

namespace silhouette {
namespace {

using testing_util::TempDir;
using testing_util::WriteBytes;

Scan SmallGrid() {
  Scan s;
  s.width = 5;
  s.height = 3;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 5; ++c) {
      s.points.push_back(testing_util::FromPolar((20 - 10.0 * c) * testing_util::kDeg,
                                                 (-10 + 10.0 * r) * testing_util::kDeg, 3.0));
      s.valid.push_back(1);
    }
  }
  return s;
}

TEST(ReadScanFileTest, DispatchesByExtensionIgnoringCase) {
  TempDir dir;
  const Scan s = SmallGrid();
  ASSERT_TRUE(WritePcdBinary(s, dir.File("A.PCD")).ok());
  ASSERT_TRUE(Write3dtk(s, dir.File("scan000.3D")).ok());
  for (const char* name : {"A.PCD", "scan000.3D"}) {
    Result<Scan> r = ReadScanFile(dir.File(name));
    ASSERT_TRUE(r.ok()) << name << ": " << r.status().ToString();
    EXPECT_EQ(r->width, 5);
    EXPECT_EQ(r->height, 3);
    EXPECT_EQ(r->CountValid(), 15);
  }
  WriteBytes(dir.File("x.Ply"),
             "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
             "property float y\nproperty float z\nend_header\n1 2 3\n");
  EXPECT_TRUE(ReadScanFile(dir.File("x.Ply")).ok());
  std::string bin(16, '\0');
  bin[3] = 0x3f;  // x = 0.5 (float bits 0x3f000000)
  WriteBytes(dir.File("k.BIN"), bin);
  EXPECT_TRUE(ReadScanFile(dir.File("k.BIN")).ok());
}

// The grid of SmallGrid with its rows stored top first (as the heldout tilting scanner
// and cameras write them): the readers reverse the rows.
Scan TopFirstSmallGrid() {
  const Scan up = SmallGrid();
  Scan s = up;
  for (int r = 0; r < s.height; ++r) {
    for (int c = 0; c < s.width; ++c) s.points[s.Index(r, c)] = up.points[up.Index(2 - r, c)];
  }
  return s;
}

// Every file point with a cell is held there, or a nearer point that occludes it is;
// every valid cell holds some file point.
void ExpectCellsHoldFilePoints(const std::vector<Eigen::Vector3f>& file_points, const Scan& scan,
                               const std::vector<int>& cells) {
  ASSERT_EQ(cells.size(), file_points.size());
  std::vector<int> uses(static_cast<size_t>(scan.size()), 0);
  for (size_t i = 0; i < cells.size(); ++i) {
    if (cells[i] < 0) continue;
    ASSERT_LT(cells[i], scan.size()) << i;
    ASSERT_TRUE(scan.IsValid(cells[i])) << i;
    const Eigen::Vector3f& held = scan.points[cells[i]];
    EXPECT_TRUE(held == file_points[i] || held.norm() < file_points[i].norm())
        << "file point " << i;
    ++uses[cells[i]];
  }
  for (int c = 0; c < scan.size(); ++c) {
    if (scan.IsValid(c)) {
      EXPECT_GT(uses[c], 0) << "cell " << c;
    }
  }
}

TEST(ReadScanFileTest, CellOfFilePointFollowsReversedRows) {
  TempDir dir;
  const Scan top_first = TopFirstSmallGrid();
  ASSERT_TRUE(WritePcdBinary(top_first, dir.File("top.pcd")).ok());
  ASSERT_TRUE(Write3dtk(top_first, dir.File("top.3d")).ok());
  for (const char* name : {"top.pcd", "top.3d"}) {
    std::vector<int> cells;
    Result<Scan> r = ReadScanFile(dir.File(name), &cells);
    ASSERT_TRUE(r.ok()) << name << ": " << r.status().ToString();
    ASSERT_EQ(cells.size(), 15u) << name;
    // File row 0 (the top) is the scan's last row.
    EXPECT_EQ(cells[0], 2 * 5) << name;
    EXPECT_EQ(cells[14], 4) << name;
    for (size_t i = 0; i < cells.size(); ++i) {
      EXPECT_LT((r->points[cells[i]] - top_first.points[i]).norm(), 1e-4) << name << " " << i;
    }
  }
  // Rows already rising: each file point keeps its index.
  ASSERT_TRUE(WritePcdBinary(SmallGrid(), dir.File("up.pcd")).ok());
  std::vector<int> cells;
  ASSERT_TRUE(ReadScanFile(dir.File("up.pcd"), &cells).ok());
  for (size_t i = 0; i < cells.size(); ++i) EXPECT_EQ(cells[i], static_cast<int>(i));
}

TEST(ReadScanFileTest, CellOfFilePointOfAnOrganizedList) {
  // An unorganized PLY: the organizer bins the list; a dropped (0,0,0) point has no cell.
  TempDir dir;
  const Scan grid = SmallGrid();
  std::vector<Eigen::Vector3f> file_points(grid.points.begin(), grid.points.end());
  file_points.insert(file_points.begin() + 3, Eigen::Vector3f::Zero());
  std::string text = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(file_points.size()) +
                     "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  for (const Eigen::Vector3f& p : file_points) {
    char line[96];
    std::snprintf(line, sizeof(line), "%.9g %.9g %.9g\n", p.x(), p.y(), p.z());
    text += line;
  }
  WriteBytes(dir.File("list.ply"), text);
  std::vector<int> cells;
  Result<Scan> r = ReadScanFile(dir.File("list.ply"), &cells);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(cells[3], -1);
  std::vector<Eigen::Vector3f> read_back = file_points;  // float text round trip
  for (Eigen::Vector3f& p : read_back) {
    for (int a = 0; a < 3; ++a) {
      char buf[32];
      std::snprintf(buf, sizeof(buf), "%.9g", p[a]);
      p[a] = std::strtof(buf, nullptr);
    }
  }
  ExpectCellsHoldFilePoints(read_back, *r, cells);
  EXPECT_EQ(std::count_if(cells.begin(), cells.end(), [](int c) { return c >= 0; }), 15);
}

TEST(ReadScanFileTest, UnknownExtensionIsAClearError) {
  for (const std::string path : {"/tmp/cloud.xyz", "/tmp/noextension"}) {
    Result<Scan> r = ReadScanFile(path);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(r.status().message().find(path + ": unknown scan file extension"), std::string::npos)
        << r.status().message();
  }
}

TEST(WriterTest, RefusesInconsistentScan) {
  TempDir dir;
  Scan s = SmallGrid();
  s.valid.pop_back();
  EXPECT_FALSE(WritePcdBinary(s, dir.File("a.pcd")).ok());
  EXPECT_FALSE(Write3dtk(s, dir.File("a.3d")).ok());
  EXPECT_EQ(WritePcdBinary(SmallGrid(), dir.File("missing/dir/a.pcd")).code(),
            StatusCode::kFailedPrecondition);
}

// A spinning lidar's grid (rows = rings, rising elevation; columns = firings over a
// full turn) with a few lost returns.
Scan RingGrid(int rings, int firings) {
  Scan s;
  s.width = firings;
  s.height = rings;
  for (int r = 0; r < rings; ++r) {
    for (int c = 0; c < firings; ++c) {
      const double e = (-10.0 + 3.0 * r) * testing_util::kDeg;
      const double a = (-180.0 + (c + 0.5) * 360.0 / firings) * testing_util::kDeg;
      const double range = 5.0 + 0.01 * ((r * 7 + c) % 13);
      s.points.push_back((range * Eigen::Vector3d(std::cos(e) * std::cos(a),
                                                  std::cos(e) * std::sin(a), std::sin(e)))
                             .cast<float>());
      s.valid.push_back((r * 31 + c) % 17 != 0);
      if (!s.valid.back()) s.points.back().setConstant(std::numeric_limits<float>::quiet_NaN());
    }
  }
  s.pose.position = Eigen::Vector3d(1, 2, 1.73);
  return s;
}

TEST(WriterTest, RingPcdIsTheSweepInFiringOrderAndReadsBackOneRowPerRing) {
  TempDir dir;
  const Scan grid = RingGrid(4, 360);
  ASSERT_TRUE(WritePcdRings(grid, dir.File("sweep.pcd")).ok());
  std::vector<int> cell_of_point;
  Result<Scan> back = ReadPcd(dir.File("sweep.pcd"), &cell_of_point);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->height, 4);
  EXPECT_GE(back->width, 360);
  ASSERT_EQ(static_cast<int>(cell_of_point.size()), grid.CountValid());
  EXPECT_EQ(back->CountValid(), grid.CountValid());
  EXPECT_LT((back->pose.position - grid.pose.position).norm(), 1e-9);
  // File point k is the k-th valid cell column by column; it reads back into its ring's
  // row, the same point.
  int k = 0;
  for (int c = 0; c < grid.width; ++c) {
    for (int r = 0; r < grid.height; ++r) {
      const int i = grid.Index(r, c);
      if (!grid.IsValid(i)) continue;
      const int cell = cell_of_point[k++];
      ASSERT_GE(cell, 0);
      EXPECT_EQ(cell / back->width, r) << "point " << k - 1;
      EXPECT_EQ(back->points[cell], grid.points[i]) << "point " << k - 1;
    }
  }
  // More rows than RingOrganizer takes rings: refused, naming the file.
  const Status st = WritePcdRings(RingGrid(RingOrganizer::kMaxRings + 1, 1), dir.File("x.pcd"));
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("x.pcd"), std::string::npos) << st.message();
}

// Damaged files (cut short, bytes overwritten) must give an error or a consistent scan,
// never a crash or an inconsistent Scan, in every format.
TEST(ReadScanFileTest, CorruptedFilesNeverCrash) {
  TempDir dir;
  Scan s;
  s.width = 24;
  s.height = 10;
  for (int r = 0; r < s.height; ++r) {
    for (int c = 0; c < s.width; ++c) {
      s.points.push_back(testing_util::FromPolar((-60 + 5.0 * c) * testing_util::kDeg,
                                                 (-20 + 4.0 * r) * testing_util::kDeg,
                                                 2.0 + 0.1 * c));
      s.valid.push_back((r + c) % 9 != 0);
      if (!s.valid.back()) s.points.back() = Eigen::Vector3f::Constant(std::nanf(""));
    }
  }
  ASSERT_TRUE(WritePcdBinary(s, dir.File("seed.pcd")).ok());
  ASSERT_TRUE(Write3dtk(s, dir.File("seed.3d")).ok());
  std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 240\nproperty float x\n"
      "property float y\nproperty float z\nproperty list uchar int idx\nend_header\n";
  std::string kitti;
  for (int i = 0; i < s.size(); ++i) {
    const Eigen::Vector3f p = s.IsValid(i) ? s.points[i] : Eigen::Vector3f(1, 1, 1);
    for (int a = 0; a < 3; ++a) testing_util::AppendRaw<float>(&ply, p[a]);
    testing_util::AppendRaw<uint8_t>(&ply, 1);
    testing_util::AppendRaw<int32_t>(&ply, i);
    for (int a = 0; a < 3; ++a) testing_util::AppendRaw<float>(&kitti, p[a]);
    testing_util::AppendRaw<float>(&kitti, 0.5f);
  }
  WriteBytes(dir.File("seed.ply"), ply);
  WriteBytes(dir.File("seed.bin"), kitti);
  std::mt19937 rng(12345);
  int ok = 0, failed = 0;
  for (const char* ext : {".pcd", ".3d", ".ply", ".bin"}) {
    const std::string seed = testing_util::ReadBytes(dir.File(std::string("seed") + ext));
    ASSERT_FALSE(seed.empty());
    for (int trial = 0; trial < 150; ++trial) {
      std::string bytes = seed;
      if (trial % 3 == 0) {
        bytes.resize(std::uniform_int_distribution<size_t>(0, bytes.size() - 1)(rng));
      } else {
        const int flips = 1 + trial % 8;
        for (int f = 0; f < flips; ++f) {
          // Bias towards the header, where damage is most dangerous.
          const size_t limit = trial % 2 ? std::min<size_t>(bytes.size(), 200) : bytes.size();
          bytes[std::uniform_int_distribution<size_t>(0, limit - 1)(rng)] =
              static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng));
        }
      }
      const std::string path = dir.File("fuzz" + std::string(ext));
      WriteBytes(path, bytes);
      Result<Scan> r = ReadScanFile(path);
      if (r.ok()) {
        ++ok;
        EXPECT_TRUE(r->Validate(std::numeric_limits<double>::infinity()).ok())
            << ext << " trial " << trial << ": " << r->Validate().ToString();
      } else {
        ++failed;
        EXPECT_NE(r.status().message().find(path), std::string::npos) << r.status().message();
      }
    }
  }
  EXPECT_GT(failed, 0);
  EXPECT_GT(ok, 0);
}

}  // namespace
}  // namespace silhouette
