// A measurement, not a target: floor labelling of the one real SemanticKITTI scan
// (HDL-64E, 64 rings) against its ground classes. The paper's rule was made for the
// dense 3DLS sweeps; a 64-ring lidar has ~0.4 deg between rows and 1.7 m mounting
// height, so this figure is for later work. Prints precision, recall and F1.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numbers>
#include <string>
#include <unordered_map>
#include <vector>

#include "silhouette/floor/floor_labeller.h"
#include "silhouette/scan/organizer.h"

namespace silhouette {
namespace {

const std::string kDir = std::string(SILHOUETTE_SHARED_DATA) + "/lidar_semantickitti_sample/";

template <typename T>
std::vector<T> ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<T> out(bytes.size() / sizeof(T));
  std::memcpy(out.data(), bytes.data(), out.size() * sizeof(T));
  return out;
}

bool IsGround(uint32_t label) {
  switch (label & 0xFFFF) {
    case 40:
    case 44:
    case 48:
    case 49:
    case 60:
    case 72:
      return true;
    default:
      return false;
  }
}
// Unlabelled, outlier and vegetation: neither ground nor clearly not.
bool Excluded(uint32_t label) {
  const uint32_t c = label & 0xFFFF;
  return c == 0 || c == 1 || c == 70;
}

struct Kitti {
  std::vector<Eigen::Vector3f> points;
  std::vector<uint32_t> labels;
};

Kitti Load() {
  Kitti k;
  const std::vector<float> xyzi = ReadAll<float>(kDir + "000000.bin");
  k.labels = ReadAll<uint32_t>(kDir + "000000.label");
  for (size_t i = 0; i + 3 < xyzi.size(); i += 4) {
    k.points.emplace_back(xyzi[i], xyzi[i + 1], xyzi[i + 2]);
  }
  return k;
}

// Organized grid plus, per cell, the index of the point it holds (-1: empty).
struct Grid {
  Scan scan;
  std::vector<int> source;
};

// Our own simple organisation: a ring ends when the azimuth, unwrapped along the point
// order, has turned a full circle (KITTI rings start near the front and turn left);
// rings ranked by mean elevation; 2048 azimuth columns; nearest point per cell.
Grid BinByRing(const Kitti& k) {
  constexpr int kCols = 2048;
  constexpr double kTwoPi = 2 * std::numbers::pi;
  std::vector<int> ring(k.points.size(), 0);
  int rings = 1;
  double turned = 0;
  for (size_t i = 1; i < k.points.size(); ++i) {
    double d = std::atan2(k.points[i].y(), k.points[i].x()) -
               std::atan2(k.points[i - 1].y(), k.points[i - 1].x());
    if (d > std::numbers::pi) d -= kTwoPi;
    if (d < -std::numbers::pi) d += kTwoPi;
    turned += d;
    if (std::abs(turned) >= kTwoPi - 0.01) {
      ++rings;
      turned = 0;
    }
    ring[i] = rings - 1;
  }
  std::vector<double> mean(rings, 0.0);
  std::vector<int> count(rings, 0);
  for (size_t i = 0; i < k.points.size(); ++i) {
    const Eigen::Vector3f& p = k.points[i];
    mean[ring[i]] += std::atan2(p.z(), std::hypot(p.x(), p.y()));
    ++count[ring[i]];
  }
  std::vector<int> order(rings);
  for (int r = 0; r < rings; ++r) order[r] = r;
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return mean[a] / count[a] < mean[b] / count[b]; });
  std::vector<int> row_of(rings);
  for (int r = 0; r < rings; ++r) row_of[order[r]] = r;
  Grid g;
  g.scan.width = kCols;
  g.scan.height = rings;
  g.scan.points.assign(kCols * rings, Eigen::Vector3f::Constant(std::nanf("")));
  g.scan.valid.assign(kCols * rings, 0);
  g.source.assign(kCols * rings, -1);
  for (size_t i = 0; i < k.points.size(); ++i) {
    const Eigen::Vector3f& p = k.points[i];
    if (!p.allFinite() || p.squaredNorm() < 1e-6f) continue;
    const double az = std::atan2(p.y(), p.x());
    const int col = std::min(
        kCols - 1, static_cast<int>((az + std::numbers::pi) / (2 * std::numbers::pi) * kCols));
    const int cell = row_of[ring[i]] * kCols + col;
    if (g.source[cell] < 0 || p.squaredNorm() < k.points[g.source[cell]].squaredNorm()) {
      g.source[cell] = static_cast<int>(i);
      g.scan.points[cell] = p;
      g.scan.valid[cell] = 1;
    }
  }
  return g;
}

// The ScanOrganizer's grid; cells are traced back to points by their exact coordinates
// (it copies the point it keeps).
Result<Grid> Organized(const Kitti& k) {
  SILHOUETTE_ASSIGN_OR_RETURN(Scan scan, ScanOrganizer(ScanOrganizer::Params{}).Organize(k.points));
  std::unordered_map<uint64_t, int> index;
  auto key = [](const Eigen::Vector3f& p) {
    uint32_t b[3];
    std::memcpy(b, p.data(), sizeof(b));
    return (uint64_t{b[0]} * 0x9E3779B97F4A7C15ull) ^ (uint64_t{b[1]} << 21) ^ b[2];
  };
  for (size_t i = 0; i < k.points.size(); ++i) index.emplace(key(k.points[i]), static_cast<int>(i));
  Grid g;
  g.source.assign(scan.size(), -1);
  for (int c = 0; c < scan.size(); ++c) {
    if (!scan.IsValid(c)) continue;
    auto it = index.find(key(scan.points[c]));
    if (it != index.end() && k.points[it->second] == scan.points[c]) g.source[c] = it->second;
  }
  g.scan = std::move(scan);
  return g;
}

void Measure(const std::string& name, const Grid& g, const Kitti& k) {
  Result<LabelGrid> labels = FloorLabeller(FloorLabeller::Params{}).Label(g.scan);
  ASSERT_TRUE(labels.ok()) << labels.status().ToString();
  int tp = 0, fp = 0, fn = 0, traced = 0;
  for (int c = 0; c < g.scan.size(); ++c) {
    if (!g.scan.IsValid(c) || g.source[c] < 0) continue;
    ++traced;
    const uint32_t truth = k.labels[g.source[c]];
    const bool said = (*labels)[c] == PointLabel::kFloor;
    if (IsGround(truth)) {
      said ? ++tp : ++fn;
    } else if (said && !Excluded(truth)) {
      ++fp;
    }
  }
  const double p = double(tp) / std::max(1, tp + fp), r = double(tp) / std::max(1, tp + fn);
  std::printf(
      "SemanticKITTI 000000 via %s (%d x %d, %d points traced): floor precision %.4f "
      "recall %.4f F1 %.4f\n",
      name.c_str(), g.scan.width, g.scan.height, traced, p, r, 2 * p * r / std::max(1e-12, p + r));
  EXPECT_GT(traced, 50000);
  EXPECT_GT(tp, 0);
}

TEST(FloorLabellerKittiTest, MeasuresGroundF1OnTheRealScan) {
  const Kitti k = Load();
  ASSERT_EQ(k.points.size(), 123389u) << "missing " << kDir;
  ASSERT_EQ(k.labels.size(), k.points.size());
  const Grid own = BinByRing(k);
  EXPECT_EQ(own.scan.height, 64);
  Measure("ring binning in the test", own, k);
  Result<Grid> organized = Organized(k);
  ASSERT_TRUE(organized.ok()) << organized.status().ToString();
  Measure("ScanOrganizer", *organized, k);
}

}  // namespace
}  // namespace silhouette
