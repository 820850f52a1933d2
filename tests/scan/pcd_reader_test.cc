#include <gtest/gtest.h>
#include <lzf.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "silhouette/scan/organizer.h"
#include "silhouette/scan/readers/scan_reader.h"
#include "tests/scan/scan_test_util.h"

namespace silhouette {
namespace {

using testing_util::AppendRaw;
using testing_util::ReadBytes;
using testing_util::RowsRise;
using testing_util::TempDir;
using testing_util::WriteBytes;

const std::string kData = std::string(SILHOUETTE_SHARED_DATA) + "/pcl_real_scans/";

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

std::string Header(const std::string& fields, const std::string& size, const std::string& type,
                   const std::string& count, int w, int h, const std::string& data) {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " +
         size + "\nTYPE " + type + "\nCOUNT " + count + "\nWIDTH " + std::to_string(w) +
         "\nHEIGHT " + std::to_string(h) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
         std::to_string(w * h) + "\nDATA " + data + "\n";
}

// A 8 x 5 grid in REP-103 with rows written top first, as cameras do.
std::vector<Eigen::Vector3f> TopFirstGrid(int w, int h) {
  std::vector<Eigen::Vector3f> pts;
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) pts.emplace_back(3.0f, 0.5f - 0.1f * c, 1.0f - 0.2f * r);
  }
  return pts;
}

TEST(PcdReaderTest, BinaryRoundTripThroughWriter) {
  TempDir dir;
  Scan s;
  s.width = 8;
  s.height = 5;
  for (int r = 0; r < 5; ++r) {
    for (int c = 0; c < 8; ++c) {
      s.points.emplace_back(2.0f + 0.01f * c, 0.4f - 0.1f * c, -0.5f + 0.3f * r);
      s.valid.push_back((r * 8 + c) % 6 != 0);
      if (!s.valid.back()) s.points.back() = Eigen::Vector3f::Constant(std::nanf(""));
    }
  }
  s.pose.position = Eigen::Vector3d(0.1, -2, 3.25);
  s.pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(1.1, Eigen::Vector3d(0, 0.6, 0.8)));
  const std::string path = dir.File("rt.pcd");
  ASSERT_TRUE(WritePcdBinary(s, path).ok());
  Result<Scan> r = ReadPcd(path);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->width, 8);
  ASSERT_EQ(r->height, 5);
  EXPECT_EQ(r->valid, s.valid);
  for (int i = 0; i < s.size(); ++i) {
    if (s.IsValid(i)) {
      EXPECT_EQ(r->points[i], s.points[i]);
    }
  }
  EXPECT_LT((r->pose.position - s.pose.position).norm(), 1e-12);
  EXPECT_LT(r->pose.orientation.angularDistance(s.pose.orientation), 1e-12);
}

TEST(PcdReaderTest, AsciiOrganizedWithPaddingFieldAndNan) {
  TempDir dir;
  // PCL's template files carry a 4-byte '_' padding field; "VERSION .7"; a NaN point;
  // rows top first (so they get flipped); VIEWPOINT gives the pose.
  std::string text =
      "# .PCD v.7 - Point Cloud Data file format\nVERSION .7\nFIELDS x y z _\nSIZE 4 4 4 1\n"
      "TYPE F F F U\nCOUNT 1 1 1 4\nWIDTH 2\nHEIGHT 2\nVIEWPOINT 1 2 3 0 1 0 0\nPOINTS 4\n"
      "DATA ascii\n"
      "3 0.5 1 0 0 128 63\r\n"
      "nan nan nan 0 0 128 63\n"
      "3 0.5 -1 0 0 128 63\n"
      "+3 -0.5 -1e0 0 0 128 63\n\n";
  WriteBytes(dir.File("a.pcd"), text);
  Result<Scan> r = ReadPcd(dir.File("a.pcd"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->width, 2);
  ASSERT_EQ(r->height, 2);
  EXPECT_EQ(r->valid, (std::vector<uint8_t>{1, 1, 1, 0}));
  EXPECT_EQ(r->points[0], Eigen::Vector3f(3, 0.5f, -1));
  EXPECT_EQ(r->points[1], Eigen::Vector3f(3, -0.5f, -1));
  EXPECT_EQ(r->points[2], Eigen::Vector3f(3, 0.5f, 1));
  EXPECT_EQ(r->pose.position, Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR(std::abs(r->pose.orientation.x()), 1.0, 1e-12);
}

TEST(PcdReaderTest, BinaryDoubleCoordinatesAndSkippedFields) {
  TempDir dir;
  const int w = 4, h = 3;
  std::vector<Eigen::Vector3f> pts = TopFirstGrid(w, h);
  std::string data =
      Header("rgb x y z label", "4 8 8 8 2", "F F F F U", "1 1 1 1 1", w, h, "binary");
  for (const Eigen::Vector3f& p : pts) {
    AppendRaw<float>(&data, 1.5f);
    AppendRaw<double>(&data, p.x());
    AppendRaw<double>(&data, p.y());
    AppendRaw<double>(&data, p.z());
    AppendRaw<uint16_t>(&data, 7);
  }
  WriteBytes(dir.File("b.pcd"), data);
  Result<Scan> r = ReadPcd(dir.File("b.pcd"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->size(), w * h);
  EXPECT_EQ(r->CountValid(), w * h);
  for (int row = 0; row < h; ++row) {
    for (int c = 0; c < w; ++c) EXPECT_EQ(r->points[r->Index(row, c)], pts[(h - 1 - row) * w + c]);
  }
}

std::string CompressedPcd(const std::vector<Eigen::Vector3f>& pts, int w, int h) {
  // Struct of arrays: all x, all y, all z, all intensity.
  std::string raw;
  for (int a = 0; a < 4; ++a) {
    for (const Eigen::Vector3f& p : pts) AppendRaw<float>(&raw, a < 3 ? p[a] : 0.25f);
  }
  std::vector<char> out(raw.size() * 2 + 64);
  const unsigned packed = lzf_compress(raw.data(), raw.size(), out.data(), out.size());
  EXPECT_GT(packed, 0u);
  std::string data =
      Header("x y z intensity", "4 4 4 4", "F F F F", "1 1 1 1", w, h, "binary_compressed");
  AppendRaw<uint32_t>(&data, packed);
  AppendRaw<uint32_t>(&data, static_cast<uint32_t>(raw.size()));
  data.append(out.data(), packed);
  return data;
}

TEST(PcdReaderTest, BinaryCompressedIsLzfStructOfArrays) {
  TempDir dir;
  const int w = 64, h = 20;
  std::vector<Eigen::Vector3f> pts = TopFirstGrid(w, h);
  pts[70] = Eigen::Vector3f::Constant(std::nanf(""));
  WriteBytes(dir.File("c.pcd"), CompressedPcd(pts, w, h));
  Result<Scan> r = ReadPcd(dir.File("c.pcd"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->width, w);
  ASSERT_EQ(r->height, h);
  EXPECT_EQ(r->CountValid(), w * h - 1);
  for (int row = 0; row < h; ++row) {
    for (int c = 0; c < w; ++c) {
      const int src = (h - 1 - row) * w + c;
      const int i = r->Index(row, c);
      EXPECT_EQ(r->IsValid(i), src != 70);
      if (src != 70) {
        EXPECT_EQ(r->points[i], pts[src]);
      }
    }
  }
}

TEST(PcdReaderTest, UnorganizedCloudIsOrganized) {
  TempDir dir;
  testing_util::RingCloud cloud = testing_util::MakeRingCloud(8, 360, 5, -15);
  std::string text =
      Header("x y z", "4 4 4", "F F F", "1 1 1", static_cast<int>(cloud.points.size()), 1, "ascii");
  for (const Eigen::Vector3f& p : cloud.points) {
    char line[96];
    std::snprintf(line, sizeof(line), "%.9g %.9g %.9g\n", p.x(), p.y(), p.z());
    text += line;
  }
  WriteBytes(dir.File("u.pcd"), text);
  Result<Scan> r = ReadPcd(dir.File("u.pcd"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->height, 8);  // one row per ring
  EXPECT_LE(r->CountValid(), static_cast<int>(cloud.points.size()));
  EXPECT_GE(r->CountValid(), static_cast<int>(cloud.points.size() * 0.98));
}

TEST(PcdReaderTest, MalformedFilesNameFileAndPlace) {
  TempDir dir;
  const std::string ok3 = Header("x y z", "4 4 4", "F F F", "1 1 1", 2, 1, "ascii");
  std::string bin = Header("x y z", "4 4 4", "F F F", "1 1 1", 2, 2, "binary");
  for (int i = 0; i < 12; ++i) AppendRaw<float>(&bin, 1.0f);
  std::vector<Eigen::Vector3f> pts = TopFirstGrid(8, 4);
  const std::string comp = CompressedPcd(pts, 8, 4);
  const size_t sizes_at = comp.find("DATA binary_compressed\n") + 23;
  std::string corrupt = comp;
  for (size_t i = sizes_at + 8; i < corrupt.size(); i += 3) corrupt[i] = static_cast<char>(0xE0);
  std::string wrong_size = comp;
  wrong_size[sizes_at + 4] ^= 0x10;
  std::string huge_packed = comp;
  huge_packed[sizes_at + 3] = 0x7f;

  struct Case {
    std::string name, data, expect;
    StatusCode code;
  };
  const std::vector<Case> cases = {
      {"data_type", Header("x y z", "4 4 4", "F F F", "1 1 1", 1, 1, "zip") + "1 2 3\n",
       ": line 11: unknown DATA type 'zip'", StatusCode::kInvalidArgument},
      {"size_count", Header("x y z", "4 4", "F F F", "1 1 1", 1, 1, "ascii") + "1 2 3\n",
       "SIZE has 2 values but FIELDS", StatusCode::kInvalidArgument},
      {"points", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nHEIGHT 1\nPOINTS 4\nDATA ascii\n",
       "POINTS 4 != WIDTH*HEIGHT", StatusCode::kInvalidArgument},
      {"bad_width", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH -3\nDATA ascii\n",
       ": line 4: bad header field WIDTH", StatusCode::kInvalidArgument},
      {"no_data", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\n", "no DATA line",
       StatusCode::kInvalidArgument},
      {"unknown_field", "FIELDS x y z\nCOLOUR red\n", ": line 2: unknown header field 'COLOUR'",
       StatusCode::kInvalidArgument},
      {"no_z", Header("x y", "4 4", "F F", "1 1", 1, 1, "ascii") + "1 2\n", "no field 'z'",
       StatusCode::kInvalidArgument},
      {"int_x", Header("x y z", "4 4 4", "U F F", "1 1 1", 1, 1, "ascii") + "1 2 3\n",
       "field 'x' must be TYPE F", StatusCode::kInvalidArgument},
      {"viewpoint", "FIELDS x y z\nVIEWPOINT 0 0 0 1 0 0 q\n",
       ": line 2: bad header field VIEWPOINT", StatusCode::kInvalidArgument},
      {"ascii_token", ok3 + "1 2 3\n4 five 6\n", ": line 13: non-numeric token 'five'",
       StatusCode::kInvalidArgument},
      {"ascii_count", ok3 + "1 2 3\n4 5          \n", ": line 13: point count mismatch",
       StatusCode::kInvalidArgument},
      {"ascii_extra", ok3 + "1 2 3\n4 5 6\n7 8 9\n", ": line 14: point count mismatch",
       StatusCode::kInvalidArgument},
      {"ascii_truncated", ok3 + "1 2 3\n", "truncated", StatusCode::kDataLoss},
      {"binary_truncated", bin.substr(0, bin.size() - 5), ": byte ", StatusCode::kDataLoss},
      {"huge_grid", Header("x y z", "4 4 4", "F F F", "1 1 1", 40000, 40000, "binary") + "abc",
       "truncated", StatusCode::kDataLoss},
      {"huge_ascii", Header("x y z", "4 4 4", "F F F", "1 1 1", 40000, 40000, "ascii") + "1 2 3\n",
       "truncated", StatusCode::kDataLoss},
      {"overflow",
       "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2147483647\nHEIGHT 2147483647\nDATA binary\n",
       "too many", StatusCode::kInvalidArgument},
      {"lzf_corrupt", corrupt, "corrupt LZF", StatusCode::kDataLoss},
      {"lzf_size", wrong_size, "uncompressed size", StatusCode::kDataLoss},
      {"lzf_packed", huge_packed, "truncated: compressed size", StatusCode::kDataLoss},
      {"lzf_missing", comp.substr(0, sizes_at + 5), "missing the compressed",
       StatusCode::kDataLoss},
      {"all_nan", Header("x y z", "4 4 4", "F F F", "1 1 1", 1, 1, "ascii") + "nan nan nan\n",
       "no finite", StatusCode::kInvalidArgument},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = dir.File(c.name + ".pcd");
    WriteBytes(path, c.data);
    Result<Scan> r = ReadPcd(path);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), c.code) << r.status().ToString();
    EXPECT_TRUE(Contains(r.status().message(), path)) << r.status().message();
    EXPECT_TRUE(Contains(r.status().message(), c.expect)) << r.status().message();
  }
}

// The real PCL files: counted and bounded independently of the reader.
struct Decoded {
  int64_t width = 0, height = 0, points = 0, finite = 0;
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e30f), hi = Eigen::Vector3f::Constant(-1e30f);
};

// Header values, then x y z from the data (binary_compressed with F4 fields, or ascii).
Decoded DecodeIndependently(const std::string& path) {
  const std::string bytes = ReadBytes(path);
  Decoded d;
  std::istringstream in(bytes);
  std::string line, data_kind;
  size_t fields = 0;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "FIELDS") {
      std::string f;
      while (ls >> f) ++fields;
    }
    if (key == "WIDTH") ls >> d.width;
    if (key == "HEIGHT") ls >> d.height;
    if (key == "POINTS") ls >> d.points;
    if (key == "DATA") {
      ls >> data_kind;
      break;
    }
  }
  auto add = [&](float x, float y, float z) {
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) return;
    ++d.finite;
    d.lo = d.lo.cwiseMin(Eigen::Vector3f(x, y, z));
    d.hi = d.hi.cwiseMax(Eigen::Vector3f(x, y, z));
  };
  if (data_kind == "ascii") {
    float x, y, z;
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      std::string t[3];
      if (!(ls >> t[0] >> t[1] >> t[2])) continue;
      x = std::strtof(t[0].c_str(), nullptr);
      y = std::strtof(t[1].c_str(), nullptr);
      z = std::strtof(t[2].c_str(), nullptr);
      add(x, y, z);
    }
    return d;
  }
  const size_t off = static_cast<size_t>(in.tellg());
  uint32_t packed, unpacked;
  std::memcpy(&packed, bytes.data() + off, 4);
  std::memcpy(&unpacked, bytes.data() + off + 4, 4);
  std::vector<char> raw(unpacked);
  EXPECT_EQ(lzf_decompress(bytes.data() + off + 8, packed, raw.data(), unpacked), unpacked);
  EXPECT_EQ(unpacked, d.points * fields * 4);
  std::vector<float> v(raw.size() / 4);
  std::memcpy(v.data(), raw.data(), v.size() * 4);
  for (int64_t i = 0; i < d.points; ++i) add(v[i], v[d.points + i], v[2 * d.points + i]);
  return d;
}

Result<Scan> TimedRead(const std::string& name) {
  const auto t0 = std::chrono::steady_clock::now();
  Result<Scan> r = ReadPcd(kData + name);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (r.ok()) {
    std::printf("[ timing ] ReadPcd %s: %d x %d, %d valid, %.1f ms\n", name.c_str(), r->width,
                r->height, r->CountValid(), ms);
  }
  return r;
}

void ExpectInside(const Scan& s, const Decoded& d) {
  for (int i = 0; i < s.size(); ++i) {
    if (!s.IsValid(i)) continue;
    ASSERT_TRUE((s.points[i].array() >= d.lo.array()).all() &&
                (s.points[i].array() <= d.hi.array()).all())
        << i;
  }
}

TEST(PcdReaderTest, RealOrganizedKinectPerson) {
  const Decoded d = DecodeIndependently(kData + "template_alignment/person.pcd");
  Result<Scan> r = TimedRead("template_alignment/person.pcd");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->width, d.width);
  EXPECT_EQ(r->height, d.height);
  EXPECT_EQ(r->size(), d.points);
  EXPECT_EQ(r->CountValid(), d.finite);  // organized: every finite point has its cell
  ExpectInside(*r, d);
  // VIEWPOINT 0 0 0 1 0 0 0: no pose known.
  EXPECT_EQ(r->pose.position, Eigen::Vector3d::Zero());
  EXPECT_LT(r->pose.orientation.angularDistance(Eigen::Quaterniond::Identity()), 1e-12);
  // Optical frame (z forward, y down): after conversion x is forward, z up, rows rise,
  // and the pose stays identity, so levelling by it leaves the sensor frame level.
  const Scan rep = ConvertOpticalToRep103(*r);
  EXPECT_EQ(rep.CountValid(), d.finite);
  EXPECT_TRUE(RowsRise(rep));
  EXPECT_LT(rep.pose.orientation.angularDistance(Eigen::Quaterniond::Identity()), 1e-12);
  EXPECT_EQ(rep.pose.position, Eigen::Vector3d::Zero());
  ASSERT_EQ(rep.width, r->width);
  ASSERT_EQ(rep.height, r->height);
  for (int row = 0; row < rep.height; ++row) {
    for (int col = 0; col < rep.width; ++col) {
      const int i = rep.Index(row, col);
      // This file stores the bottom row first (row 0 lies 0.6 m below the camera's
      // axis, y down), so OrientRowsUpward keeps the order.
      const int o = r->Index(row, col);
      ASSERT_EQ(rep.IsValid(i), r->IsValid(o)) << row << "," << col;
      if (!rep.IsValid(i)) continue;
      const Eigen::Vector3f& q = r->points[o];
      ASSERT_EQ(rep.points[i], Eigen::Vector3f(q.z(), -q.x(), -q.y())) << row << "," << col;
      ASSERT_GT(rep.points[i].x(), 0.0f);
    }
  }
}

TEST(PcdReaderTest, RealOrganizedTableSceneWithRgb) {
  const Decoded d = DecodeIndependently(kData + "table_scene_mug_stereo_textured.pcd");
  Result<Scan> r = TimedRead("table_scene_mug_stereo_textured.pcd");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->width, d.width);
  EXPECT_EQ(r->height, d.height);
  EXPECT_EQ(r->CountValid(), d.finite);
  ExpectInside(*r, d);
}

TEST(PcdReaderTest, RealRoomScanCompressedUnorganized) {
  for (const char* name : {"room_scan1.pcd", "room_scan2.pcd"}) {
    SCOPED_TRACE(name);
    const Decoded d = DecodeIndependently(kData + name);
    ASSERT_EQ(d.height, 1);
    Result<Scan> r = TimedRead(name);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_GT(r->height, 1);
    EXPECT_LE(r->CountValid(), d.finite);
    // The scanner passes each sweep direction twice, so about half the points share a
    // cell with a nearer one; what must hold is that the grid matches the sweeps: the
    // scan covers the whole sphere, so nearly every cell has a return.
    EXPECT_GE(r->CountValid(), 0.4 * d.finite);
    EXPECT_GE(r->CountValid(), 0.8 * r->size());
    ExpectInside(*r, d);
    EXPECT_TRUE(r->Validate().ok());
  }
}

TEST(PcdReaderTest, RealAsciiIsmCloud) {
  const Decoded d = DecodeIndependently(kData + "ism_test_michael.pcd");
  ASSERT_EQ(d.finite, d.points);
  Result<Scan> r = TimedRead("ism_test_michael.pcd");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  // A mesh sampled all round, not a scan from the origin: points behind others in
  // the same direction are occluded, so only an upper bound holds.
  EXPECT_LE(r->CountValid(), d.points);
  EXPECT_GT(r->CountValid(), 0);
  ExpectInside(*r, d);
}

}  // namespace
}  // namespace silhouette
