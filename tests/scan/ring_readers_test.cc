// The readers organize clouds that carry a beam id (PCD `ring` field, PLY `ring`
// property, KITTI .bin with a .ring sidecar) by RingOrganizer.
#include <gtest/gtest.h>
#include <lzf.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "silhouette/scan/readers/scan_reader.h"
#include "silhouette/scan/ring_organizer.h"
#include "tests/scan/scan_test_util.h"

namespace silhouette {
namespace {

using testing_util::AppendRaw;
using testing_util::MakeTwoUnitSweep;
using testing_util::TempDir;
using testing_util::TwoUnitSweep;
using testing_util::WriteBytes;

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

const TwoUnitSweep& Sweep() {
  static const TwoUnitSweep sweep = [] {
    const double tilt[2] = {3.0, -2.0};
    return MakeTwoUnitSweep(360, tilt, 0.05);
  }();
  return sweep;
}

// The reader's grid is RingOrganizer's on the same points and ids: a row per ring,
// every point kept.
void ExpectRingGrid(const Result<Scan>& read) {
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  const TwoUnitSweep& s = Sweep();
  Result<Scan> want = RingOrganizer({}).Organize(s.points, s.rings);
  ASSERT_TRUE(want.ok()) << want.status().ToString();
  EXPECT_EQ(read->height, 64);
  ASSERT_EQ(read->width, want->width);
  ASSERT_EQ(read->height, want->height);
  EXPECT_EQ(read->CountValid(), static_cast<int>(s.points.size()));
  ASSERT_EQ(read->valid, want->valid);
  for (int i = 0; i < want->size(); ++i) {
    if (want->IsValid(i)) {
      ASSERT_EQ(read->points[i], want->points[i]) << i;
    }
  }
}

std::string PcdHeader(const std::string& fields, const std::string& size, const std::string& type,
                      int w, int h, const std::string& data) {
  const int nf = static_cast<int>(std::count(fields.begin(), fields.end(), ' ')) + 1;
  std::string count;
  for (int f = 0; f < nf; ++f) count += f ? " 1" : "1";
  return "VERSION 0.7\nFIELDS " + fields + "\nSIZE " + size + "\nTYPE " + type + "\nCOUNT " +
         count + "\nWIDTH " + std::to_string(w) + "\nHEIGHT " + std::to_string(h) + "\nPOINTS " +
         std::to_string(w * h) + "\nDATA " + data + "\n";
}

TEST(RingReadersTest, PcdAsciiUint16Ring) {
  TempDir dir;
  const TwoUnitSweep& s = Sweep();
  const int n = static_cast<int>(s.points.size());
  std::string text = PcdHeader("x y z intensity ring", "4 4 4 4 2", "F F F F U", n, 1, "ascii");
  for (int i = 0; i < n; ++i) {
    char line[128];
    std::snprintf(line, sizeof(line), "%.9g %.9g %.9g 7 %d\n", s.points[i].x(), s.points[i].y(),
                  s.points[i].z(), s.rings[i]);
    text += line;
  }
  WriteBytes(dir.File("a.pcd"), text);
  ExpectRingGrid(ReadPcd(dir.File("a.pcd")));
  ExpectRingGrid(ReadScanFile(dir.File("a.pcd")));
}

TEST(RingReadersTest, PcdBinaryUint8RingAndCompressedInt32Ring) {
  TempDir dir;
  const TwoUnitSweep& s = Sweep();
  const int n = static_cast<int>(s.points.size());
  // Array of structs: ring (uint8) before the coordinates, padding after.
  std::string bin = PcdHeader("ring x y z _", "1 4 4 4 1", "U F F F U", n, 1, "binary");
  for (int i = 0; i < n; ++i) {
    AppendRaw<uint8_t>(&bin, static_cast<uint8_t>(s.rings[i]));
    for (int a = 0; a < 3; ++a) AppendRaw<float>(&bin, s.points[i][a]);
    AppendRaw<uint8_t>(&bin, 0);
  }
  WriteBytes(dir.File("b.pcd"), bin);
  ExpectRingGrid(ReadPcd(dir.File("b.pcd")));

  // Struct of arrays, LZF: x..., y..., z..., ring... (int32).
  std::string raw;
  for (int a = 0; a < 3; ++a) {
    for (int i = 0; i < n; ++i) AppendRaw<float>(&raw, s.points[i][a]);
  }
  for (int i = 0; i < n; ++i) AppendRaw<int32_t>(&raw, s.rings[i]);
  std::vector<char> packed(raw.size() * 2 + 64);
  const unsigned size = lzf_compress(raw.data(), raw.size(), packed.data(), packed.size());
  ASSERT_GT(size, 0u);
  std::string c = PcdHeader("x y z ring", "4 4 4 4", "F F F I", n, 1, "binary_compressed");
  AppendRaw<uint32_t>(&c, size);
  AppendRaw<uint32_t>(&c, static_cast<uint32_t>(raw.size()));
  c.append(packed.data(), size);
  WriteBytes(dir.File("c.pcd"), c);
  ExpectRingGrid(ReadPcd(dir.File("c.pcd")));
}

// An organized cloud (Ouster's) keeps its grid; the ring field is not needed there.
TEST(RingReadersTest, PcdOrganizedCloudKeepsItsGrid) {
  TempDir dir;
  std::string text = PcdHeader("x y z ring", "4 4 4 2", "F F F U", 3, 2, "ascii");
  text += "1 0 -0.1 0\n1 0.1 -0.1 0\n1 0.2 -0.1 0\n1 0 0.1 1\n1 0.1 0.1 1\n1 0.2 0.1 1\n";
  WriteBytes(dir.File("o.pcd"), text);
  Result<Scan> r = ReadPcd(dir.File("o.pcd"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->width, 3);
  EXPECT_EQ(r->height, 2);
  EXPECT_EQ(r->points[r->Index(1, 2)], Eigen::Vector3f(1, 0.2f, 0.1f));
}

TEST(RingReadersTest, PcdBadRingIsInvalidArgument) {
  TempDir dir;
  struct Case {
    std::string name, text, want;
  } cases[] = {
      {"float", PcdHeader("x y z ring", "4 4 4 4", "F F F F", 1, 1, "ascii") + "1 2 3 4\n",
       "field 'ring' must be TYPE I or U, COUNT 1"},
      {"negative",
       PcdHeader("x y z ring", "4 4 4 2", "F F F I", 2, 1, "ascii") + "1 2 3 4\n1 2 3 -1\n",
       "point 1: ring -1 outside [0, 65535]"},
      {"huge", PcdHeader("x y z ring", "4 4 4 4", "F F F U", 1, 1, "ascii") + "1 2 3 70000\n",
       "point 0: ring 70000 outside"},
      {"not_integer", PcdHeader("x y z ring", "4 4 4 2", "F F F U", 1, 1, "ascii") + "1 2 3 1.5\n",
       "ring '1.5' is not an integer"},
  };
  for (const Case& c : cases) {
    const std::string path = dir.File(c.name + ".pcd");
    WriteBytes(path, c.text);
    Result<Scan> r = ReadPcd(path);
    ASSERT_FALSE(r.ok()) << c.name;
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << c.name;
    EXPECT_TRUE(Contains(r.status().message(), path)) << r.status().message();
    EXPECT_TRUE(Contains(r.status().message(), c.want)) << c.name << ": " << r.status().message();
  }
}

TEST(RingReadersTest, PlyAsciiAndBinaryRing) {
  TempDir dir;
  const TwoUnitSweep& s = Sweep();
  const int n = static_cast<int>(s.points.size());
  std::string text = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(n) +
                     "\nproperty float x\nproperty float y\nproperty float z\n"
                     "property ushort ring\nend_header\n";
  for (int i = 0; i < n; ++i) {
    char line[128];
    std::snprintf(line, sizeof(line), "%.9g %.9g %.9g %d\n", s.points[i].x(), s.points[i].y(),
                  s.points[i].z(), s.rings[i]);
    text += line;
  }
  WriteBytes(dir.File("a.ply"), text);
  ExpectRingGrid(ReadPly(dir.File("a.ply")));

  std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(n) +
                    "\nproperty uchar ring\nproperty float x\nproperty float y\n"
                    "property float z\nend_header\n";
  for (int i = 0; i < n; ++i) {
    AppendRaw<uint8_t>(&bin, static_cast<uint8_t>(s.rings[i]));
    for (int a = 0; a < 3; ++a) AppendRaw<float>(&bin, s.points[i][a]);
  }
  WriteBytes(dir.File("b.ply"), bin);
  ExpectRingGrid(ReadPly(dir.File("b.ply")));
  ExpectRingGrid(ReadScanFile(dir.File("b.ply")));
}

TEST(RingReadersTest, PlyBadRingIsInvalidArgument) {
  TempDir dir;
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\n";
  WriteBytes(dir.File("f.ply"), head + "property float ring\nend_header\n1 2 3 4\n");
  Result<Scan> r = ReadPly(dir.File("f.ply"));
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(r.status().message(), "vertex property ring must be an integer type"))
      << r.status().message();
  WriteBytes(dir.File("n.ply"), head + "property int ring\nend_header\n1 2 3 -4\n");
  r = ReadPly(dir.File("n.ply"));
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(r.status().message(), "point 0: ring -4 outside")) << r.status().message();
}

std::string KittiBytes(const std::vector<Eigen::Vector3f>& points) {
  std::string bin;
  for (const Eigen::Vector3f& p : points) {
    for (int a = 0; a < 3; ++a) AppendRaw<float>(&bin, p[a]);
    AppendRaw<float>(&bin, 0.5f);
  }
  return bin;
}

TEST(RingReadersTest, KittiBinPicksUpItsRingSidecar) {
  TempDir dir;
  const TwoUnitSweep& s = Sweep();
  WriteBytes(dir.File("sweep.bin"), KittiBytes(s.points));
  // Without the sidecar: ScanOrganizer's grid.
  ASSERT_TRUE(ReadKittiBin(dir.File("sweep.bin")).ok());

  std::string ring;
  for (int id : s.rings) ring.push_back(static_cast<char>(id));
  WriteBytes(dir.File("sweep.ring"), ring);
  EXPECT_EQ(KittiRingPath(dir.File("sweep.bin")), dir.File("sweep.ring"));
  ExpectRingGrid(ReadKittiBin(dir.File("sweep.bin")));
  ExpectRingGrid(ReadScanFile(dir.File("sweep.bin")));
  Result<std::vector<int>> ids = ReadKittiRings(dir.File("sweep.ring"));
  ASSERT_TRUE(ids.ok());
  EXPECT_EQ(*ids, s.rings);
  // The raw points keep the file's order, sidecar or not.
  Result<std::vector<Eigen::Vector3f>> raw = ReadKittiBinPoints(dir.File("sweep.bin"));
  ASSERT_TRUE(raw.ok());
  EXPECT_EQ(*raw, s.points);

  // A sidecar of another size is an error naming both files, not a silent fallback.
  ring.pop_back();
  WriteBytes(dir.File("sweep.ring"), ring);
  Result<Scan> bad = ReadKittiBin(dir.File("sweep.bin"));
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  const std::string want = dir.File("sweep.ring") + ": " + std::to_string(s.points.size() - 1) +
                           " beam ids (one byte each) for the " + std::to_string(s.points.size()) +
                           " points of " + dir.File("sweep.bin");
  EXPECT_EQ(bad.status().message(), want);
  EXPECT_EQ(ReadKittiRings(dir.File("none.ring")).status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace silhouette
