// Fixtures for the scan tests: a temporary directory per test and synthetic scanner
// point lists whose true grid is known.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <string>
#include <vector>

#include "silhouette/scan/scan.h"

namespace silhouette::testing_util {

inline constexpr double kDeg = std::numbers::pi / 180.0;

// A fresh directory removed with its contents when the fixture ends.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("silhouette_scan_") + std::to_string(::getpid()) + "_" +
                       (info ? std::string(info->test_suite_name()) + "_" + info->name() : "x");
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

inline void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << path;
}

inline std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

template <typename T>
void AppendRaw(std::string* out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out->append(b, sizeof(T));
}

inline Eigen::Vector3f FromPolar(double az, double el, double range) {
  return Eigen::Vector3f(static_cast<float>(range * std::cos(el) * std::cos(az)),
                         static_cast<float>(range * std::cos(el) * std::sin(az)),
                         static_cast<float>(range * std::sin(el)));
}

// A smooth, non-constant range so that neighbouring cells differ (a room-like shell).
inline double SceneRange(double az, double el) {
  return 4.0 + 1.5 * std::sin(3 * az) * std::cos(2 * el) + 0.5 * std::cos(5 * el);
}

// Spinning multi-beam lidar written ring by ring (as KITTI's .bin): `rings` rings with
// unevenly spaced elevations from el_low to el_high, `per_ring` points per revolution.
struct RingCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<double> ring_elevation;  // ring k's elevation (radians), in write order
  int per_ring = 0;
};

inline RingCloud MakeRingCloud(int rings, int per_ring, double el_high_deg, double el_low_deg) {
  RingCloud c;
  c.per_ring = per_ring;
  for (int k = 0; k < rings; ++k) {
    // Denser near the top (as the HDL-64E): quadratic spacing, written top ring first.
    const double t = static_cast<double>(k) / (rings - 1);
    const double el = (el_high_deg + (el_low_deg - el_high_deg) * (0.6 * t + 0.4 * t * t)) * kDeg;
    c.ring_elevation.push_back(el);
    for (int j = 0; j < per_ring; ++j) {
      const double az = -std::numbers::pi + (j + 0.5) * 2 * std::numbers::pi / per_ring;
      c.points.push_back(FromPolar(az, el, SceneRange(az, el)));
    }
  }
  return c;
}

// Two spinning 32-beam units merged into one list (as Argoverse 2's stacked VLP-32Cs):
// unit u's beams get ring ids 32 u + a shuffled beam number (ids not in elevation
// order), each unit is tilted about the y axis (tilt_deg[u]: its beams' elevations rise
// and fall over a revolution and cross the other unit's), the units fire `firings`
// times per revolution half a step apart, and the list is in firing order (rings
// interleaved). About `drop` of the returns are missing (sky), chosen by a fixed seed.
struct TwoUnitSweep {
  std::vector<Eigen::Vector3f> points;
  std::vector<int> rings;
  std::vector<double> beam_elevation;  // by ring id, before the tilt (radians)
};

inline TwoUnitSweep MakeTwoUnitSweep(int firings, const double tilt_deg[2], double drop) {
  TwoUnitSweep s;
  s.beam_elevation.resize(64);
  const int shuffle[32] = {17, 3, 28, 9,  0, 22, 14, 31, 5,  26, 11, 19, 2,  30, 7,  24,
                           13, 1, 20, 27, 8, 16, 29, 4,  23, 10, 18, 6,  25, 12, 21, 15};
  for (int u = 0; u < 2; ++u) {
    for (int b = 0; b < 32; ++b) {
      // Unevenly spaced from -25 to +15 deg (denser low); the second unit's
      // beams sit between the first's.
      const double t = (b + 0.5 * u) / 32.0;
      const double el = -25.0 + 40.0 * (0.2 * t + 0.8 * t * t);
      s.beam_elevation[32 * u + shuffle[b]] = el * kDeg;
    }
  }
  uint64_t state = 2006;
  auto uniform = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  for (int j = 0; j < firings; ++j) {
    for (int u = 0; u < 2; ++u) {
      const double az = -std::numbers::pi + (j + 0.5 * u) * 2 * std::numbers::pi / firings;
      const double tilt = tilt_deg[u] * kDeg;
      for (int id = 32 * u; id < 32 * u + 32; ++id) {
        if (uniform() < drop) continue;
        const double el = s.beam_elevation[id];
        const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                std::sin(el));
        // Pitch the unit: rotate about y.
        const Eigen::Vector3d dir(d.x() * std::cos(tilt) - d.z() * std::sin(tilt), d.y(),
                                  d.x() * std::sin(tilt) + d.z() * std::cos(tilt));
        const double range =
            SceneRange(std::atan2(dir.y(), dir.x()), std::asin(std::clamp(dir.z(), -1.0, 1.0)));
        s.points.push_back((dir * range).cast<float>());
        s.rings.push_back(id);
      }
    }
  }
  return s;
}

// Median elevation (radians) of the valid points of one grid row; NaN when empty.
inline double RowMedianElevation(const Scan& s, int row,
                                 const Eigen::Vector3f& from = Eigen::Vector3f::Zero()) {
  std::vector<double> el;
  for (int c = 0; c < s.width; ++c) {
    const int i = s.Index(row, c);
    if (!s.IsValid(i)) continue;
    const Eigen::Vector3f p = s.points[i] - from;
    el.push_back(std::atan2(p.z(), std::hypot(p.x(), p.y())));
  }
  if (el.empty()) return std::nan("");
  std::nth_element(el.begin(), el.begin() + el.size() / 2, el.end());
  return el[el.size() / 2];
}

// A pitching 2D line scanner (3DTK example scans, the paper's AIS 3DLS): `lines` lines of
// `per_line` points from the right (-90 deg) to the left (+90 deg), tilted from
// tilt_first_deg to tilt_last_deg. Line i, point j is the grid cell (i, j).
inline std::vector<Eigen::Vector3f> MakePitchingScan(int per_line, int lines, double tilt_first_deg,
                                                     double tilt_last_deg) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < lines; ++i) {
    const double tilt =
        (tilt_first_deg + (tilt_last_deg - tilt_first_deg) * i / (lines - 1)) * kDeg;
    for (int j = 0; j < per_line; ++j) {
      // Beam in the scanner's plane, then the plane pitched about the y (left) axis.
      const double a = (-90.0 + 180.0 * j / (per_line - 1)) * kDeg;
      const Eigen::Vector3d in_plane(std::cos(a), std::sin(a), 0.0);
      const Eigen::Vector3d dir(in_plane.x() * std::cos(tilt), in_plane.y(),
                                in_plane.x() * std::sin(tilt));
      const double az = std::atan2(dir.y(), dir.x());
      const double el = std::asin(std::clamp(dir.z(), -1.0, 1.0));
      pts.push_back((dir * SceneRange(az, el)).cast<float>());
    }
  }
  return pts;
}

// Mean elevation (radians) of the valid points of one grid row.
inline double RowElevation(const Scan& s, int row) {
  double sum = 0;
  int n = 0;
  for (int c = 0; c < s.width; ++c) {
    const int i = s.Index(row, c);
    if (!s.IsValid(i)) continue;
    const Eigen::Vector3f& p = s.points[i];
    sum += std::atan2(p.z(), std::hypot(p.x(), p.y()));
    ++n;
  }
  return n ? sum / n : std::nan("");
}

// Mean elevation of the first populated row below that of the last populated row.
inline bool RowsRise(const Scan& s) {
  int lo = 0, hi = s.height - 1;
  while (lo < s.height && std::isnan(RowElevation(s, lo))) ++lo;
  while (hi >= 0 && std::isnan(RowElevation(s, hi))) --hi;
  return lo < hi && RowElevation(s, lo) < RowElevation(s, hi);
}

}  // namespace silhouette::testing_util
