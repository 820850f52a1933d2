#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "silhouette/scan/readers/scan_reader.h"
#include "tests/scan/scan_test_util.h"

namespace silhouette {
namespace {

using testing_util::AppendRaw;
using testing_util::TempDir;
using testing_util::WriteBytes;

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// Pitching-scanner sweeps (a known grid) as the vertex list.
std::vector<Eigen::Vector3f> Vertices() { return testing_util::MakePitchingScan(37, 12, -20, 30); }

void ExpectSweepGrid(const Scan& s, const std::vector<Eigen::Vector3f>& v, float tol) {
  ASSERT_EQ(s.width, 37);
  ASSERT_EQ(s.height, 12);
  for (int i = 0; i < s.size(); ++i) {
    ASSERT_TRUE(s.IsValid(i));
    ASSERT_LT((s.points[i] - v[i]).norm(), tol) << i;
  }
}

TEST(PlyReaderTest, AsciiSkipsOtherElementsAndProperties) {
  TempDir dir;
  const std::vector<Eigen::Vector3f> v = Vertices();
  std::string text =
      "ply\nformat ascii 1.0\ncomment made by hand\nobj_info test\n"
      "element camera 2\nproperty float fov\nproperty list uchar int ids\n"
      "element vertex " +
      std::to_string(v.size()) +
      "\n"
      "property uchar red\nproperty float x\nproperty float y\nproperty list uint8 float extra\n"
      "property double z\nproperty int16 label\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "60 3 1 2 3\n45 0\n";
  for (size_t i = 0; i < v.size(); ++i) {
    char line[160];
    std::snprintf(line, sizeof(line), "200 %.9g %.9g 2 0.5 0.25 %.17g -4\r\n", v[i].x(), v[i].y(),
                  static_cast<double>(v[i].z()));
    text += line;
  }
  text += "3 0 1 2\n";
  WriteBytes(dir.File("a.ply"), text);
  Result<Scan> r = ReadPly(dir.File("a.ply"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ExpectSweepGrid(*r, v, 1e-6f);
}

TEST(PlyReaderTest, BinaryLittleEndianWithDoublesAndLists) {
  TempDir dir;
  const std::vector<Eigen::Vector3f> v = Vertices();
  std::string data =
      "ply\nformat binary_little_endian 1.0\n"
      "element meta 2\nproperty list ushort short codes\nproperty uint id\n"
      "element vertex " +
      std::to_string(v.size()) +
      "\n"
      "property double x\nproperty double y\nproperty double z\nproperty uchar red\n"
      "property list int32 float32 extra\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  // meta: a list of 2 shorts + uint, then a list of 0 shorts + uint.
  AppendRaw<uint16_t>(&data, 2);
  AppendRaw<int16_t>(&data, -1);
  AppendRaw<int16_t>(&data, 5);
  AppendRaw<uint32_t>(&data, 9);
  AppendRaw<uint16_t>(&data, 0);
  AppendRaw<uint32_t>(&data, 10);
  for (size_t i = 0; i < v.size(); ++i) {
    AppendRaw<double>(&data, v[i].x());
    AppendRaw<double>(&data, v[i].y());
    AppendRaw<double>(&data, v[i].z());
    AppendRaw<uint8_t>(&data, 255);
    AppendRaw<int32_t>(&data, static_cast<int32_t>(i % 3));
    for (size_t k = 0; k < i % 3; ++k) AppendRaw<float>(&data, 1.0f);
  }
  AppendRaw<uint8_t>(&data, 3);  // face
  for (int k = 0; k < 3; ++k) AppendRaw<int32_t>(&data, k);
  WriteBytes(dir.File("b.ply"), data);
  Result<Scan> r = ReadPly(dir.File("b.ply"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ExpectSweepGrid(*r, v, 1e-6f);
}

TEST(PlyReaderTest, MalformedFilesNameFileAndPlace) {
  TempDir dir;
  const std::string head3 =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float "
      "z\nend_header\n";
  std::string bin =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float "
      "y\nproperty float z\nend_header\n";
  for (int i = 0; i < 9; ++i) AppendRaw<float>(&bin, 1.0f + i);
  std::string bin_list =
      "ply\nformat binary_little_endian 1.0\nelement junk 1\nproperty list uchar double d\nelement "
      "vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  AppendRaw<uint8_t>(&bin_list, 200);  // 200 doubles announced, none present
  struct Case {
    std::string name, data, expect;
    StatusCode code;
  };
  const std::vector<Case> cases = {
      {"magic", "plx\nformat ascii 1.0\n", ": line 1: not a PLY file",
       StatusCode::kInvalidArgument},
      {"no_end", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "no end_header",
       StatusCode::kInvalidArgument},
      {"format", "ply\nformat zip 1.0\nend_header\n", ": line 2: bad header: unknown format",
       StatusCode::kInvalidArgument},
      {"big_endian", "ply\nformat binary_big_endian 1.0\nend_header\n", "binary_big_endian",
       StatusCode::kUnimplemented},
      {"type", "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n",
       ": line 4: bad header: unknown type 'quad'", StatusCode::kInvalidArgument},
      {"no_vertex", "ply\nformat ascii 1.0\nelement face 0\nend_header\n", "no 'element vertex'",
       StatusCode::kInvalidArgument},
      {"int_x",
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty int x\nproperty float y\nproperty float "
       "z\nend_header\n1 2 3\n",
       "must be float or double", StatusCode::kInvalidArgument},
      {"no_z",
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 "
       "2\n",
       "no property z", StatusCode::kInvalidArgument},
      {"ascii_token", head3 + "1 2 3\n4 y 6\n", ": line 9: non-numeric token 'y'",
       StatusCode::kInvalidArgument},
      {"ascii_truncated", head3 + "1 2 3\n4 5          \n", "truncated in vertex 1 of 2",
       StatusCode::kDataLoss},
      {"ascii_huge",
       "ply\nformat ascii 1.0\nelement vertex 2000000000\nproperty float x\nproperty float "
       "y\nproperty float z\nend_header\n1 2 3\n",
       "truncated", StatusCode::kDataLoss},
      {"binary_truncated", bin.substr(0, bin.size() - 2), ": byte ", StatusCode::kDataLoss},
      {"binary_list", bin_list, "truncated list", StatusCode::kDataLoss},
      {"binary_huge",
       "ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\nproperty float "
       "x\nproperty float y\nproperty float z\nend_header\nabc",
       "truncated", StatusCode::kDataLoss},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = dir.File(c.name + ".ply");
    WriteBytes(path, c.data);
    Result<Scan> r = ReadPly(path);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), c.code) << r.status().ToString();
    EXPECT_TRUE(Contains(r.status().message(), path)) << r.status().message();
    EXPECT_TRUE(Contains(r.status().message(), c.expect)) << r.status().message();
  }
}

}  // namespace
}  // namespace silhouette
