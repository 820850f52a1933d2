#include "silhouette/floor/floor_refinement.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "silhouette/core/simd.h"

// The vector helpers are internal and always inlined; their ABI is irrelevant.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace silhouette::internal {
namespace {

// Levelled height only (no radius: no square root).
inline float Height(const SweepSetup& s, const Eigen::Vector3f& p) {
  return s.level[2][0] * p.x() + s.level[2][1] * p.y() + s.level[2][2] * p.z();
}

// Least-squares sums of a plane h = a + b x + c y over a set of points.
struct PlaneSums {
  double n = 0, x = 0, y = 0, h = 0, xx = 0, xy = 0, yy = 0, xh = 0, yh = 0;
  void Add(const PlaneSums& o) {
    n += o.n;
    x += o.x;
    y += o.y;
    h += o.h;
    xx += o.xx;
    xy += o.xy;
    yy += o.yy;
    xh += o.xh;
    yh += o.yh;
  }
};

struct Plane {
  bool ok = false;
  float a = 0, b = 0, c = 0;
  float Residual(float px, float py, float ph) const { return ph - (a + b * px + c * py); }
};

// The plane through the points' centroid whose gradient solves the centred normal
// equations, with a small ridge that keeps the gradient level along directions the
// points do not span (a single ring's arc: its radial slope is unknown).
Plane Fit(const PlaneSums& s, int min_points, double max_gradient) {
  Plane p;
  if (s.n < std::max(min_points, 3)) return p;
  const double mx = s.x / s.n, my = s.y / s.n, mh = s.h / s.n;
  const double ridge = 1e-2 * s.n;  // m^2: 0.1 m of spread per point
  const double cxx = s.xx - s.n * mx * mx + ridge, cyy = s.yy - s.n * my * my + ridge;
  const double cxy = s.xy - s.n * mx * my;
  const double cxh = s.xh - s.n * mx * mh, cyh = s.yh - s.n * my * mh;
  const double det = cxx * cyy - cxy * cxy;
  if (!(det > 0)) return p;
  const double b = (cyy * cxh - cxy * cyh) / det, c = (cxx * cyh - cxy * cxh) / det;
  if (!(b * b + c * c <= max_gradient * max_gradient)) return p;
  p.ok = true;
  p.a = static_cast<float>(mh - b * mx - c * my);
  p.b = static_cast<float>(b);
  p.c = static_cast<float>(c);
  return p;
}

// Per tile, lane-wise sums of its floor points (Total() adds the lanes up in double).
struct alignas(32) LaneSums {
  VecF n, x, y, h, xx, xy, yy, xh, yh;
  SILHOUETTE_INLINE void Add(VecI mask, VecF px, VecF py, VecF ph) {
    // Zero in the other lanes (their points may be NaN: invalid cells).
    px = Select(mask, px, VecF{});
    py = Select(mask, py, VecF{});
    ph = Select(mask, ph, VecF{});
    n += Select(mask, Splat(1.0f), VecF{});
    x += px;
    y += py;
    h += ph;
    xx += px * px;
    xy += px * py;
    yy += py * py;
    xh += px * ph;
    yh += py * ph;
  }
  PlaneSums Total() const {
    PlaneSums t;
    for (int l = 0; l < kLanes; ++l) {
      t.n += n[l];
      t.x += x[l];
      t.y += y[l];
      t.h += h[l];
      t.xx += xx[l];
      t.xy += xy[l];
      t.yy += yy[l];
      t.xh += xh[l];
      t.yh += yh[l];
    }
    return t;
  }
};

// One pass of RejectAboveGroundPlanes over the grid, kLanes cells of a row at a time,
// for each tile a group of cells touches (one, unless it straddles a tile boundary),
// with the floor points' levelled coordinates: pass 0 adds them to acc (lane-wise
// float sums: a lane of a tile sums a few tens of points); pass 1 those within the band
// of their tile's plane (all, for a tile without one); pass 2 appends the cells of
// those above the band to *rejected.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void PlanePass(const SweepSetup& s, const LabelGrid& labels, int tile_rows,
               const std::vector<int32_t>& col_tile, int tiles_across, int pass,
               std::vector<LaneSums>& acc, const std::vector<Plane>& planes, float band,
               std::vector<int>* rejected) {
  const Scan& scan = *s.scan;
  const int width = scan.width, groups = (width + kLanes - 1) / kLanes;
  const VecI lane_byte = {0, 8, 16, 24, 0, 8, 16, 24};
  for (int row = 0; row < scan.height; ++row) {
    const int base = (row / tile_rows) * tiles_across;
    for (int g = 0; g < groups; ++g) {
      const int c0 = g * kLanes, lanes = std::min(kLanes, width - c0);
      const size_t i0 = static_cast<size_t>(row) * width + c0;
      VecF x{}, y{}, z{};
      VecI floor{};
      if (lanes == kLanes) {
        // Each lane tests its own byte of the 8 labels.
        uint32_t half[2];
        std::memcpy(half, &labels[i0], sizeof(half));
        const VecI bytes = {static_cast<int32_t>(half[0]), static_cast<int32_t>(half[0]),
                            static_cast<int32_t>(half[0]), static_cast<int32_t>(half[0]),
                            static_cast<int32_t>(half[1]), static_cast<int32_t>(half[1]),
                            static_cast<int32_t>(half[1]), static_cast<int32_t>(half[1])};
        floor = ((bytes >> lane_byte) & 0xFF) == static_cast<int32_t>(PointLabel::kFloor);
        if (!Any(floor)) continue;
        LoadPoints(&scan.points[i0], &x, &y, &z);
      } else {
        for (int l = 0; l < lanes; ++l) {
          floor[l] = labels[i0 + l] == PointLabel::kFloor ? -1 : 0;
          x[l] = scan.points[i0 + l].x();
          y[l] = scan.points[i0 + l].y();
          z[l] = scan.points[i0 + l].z();
        }
        if (!Any(floor)) continue;
      }
      const VecF lx = s.level[0][0] * x + s.level[0][1] * y + s.level[0][2] * z;
      const VecF ly = s.level[1][0] * x + s.level[1][1] * y + s.level[1][2] * z;
      const VecF lh = s.level[2][0] * x + s.level[2][1] * y + s.level[2][2] * z;
      // The tiles the group touches: one, unless it straddles a tile boundary.
      VecI lane_tile;
      std::memcpy(&lane_tile, &col_tile[c0], sizeof(lane_tile));
      for (int t = col_tile[c0], last = col_tile[c0 + lanes - 1]; t <= last; ++t) {
        const VecI mask = floor & (lane_tile == t);
        if (!Any(mask)) continue;
        const int tile = base + t;
        if (pass == 0) {
          acc[tile].Add(mask, lx, ly, lh);
          continue;
        }
        const Plane& pl = planes[tile];
        const VecF residual = lh - (pl.a + pl.b * lx + pl.c * ly);
        if (pass == 1) {
          // Refit: the points within the band of the first plane (all, without one).
          const VecI in = pl.ok ? mask & (residual <= band) & (residual >= -band) : mask;
          acc[tile].Add(in, lx, ly, lh);
        } else if (pl.ok) {
          const VecI above = mask & (residual > band);
          if (!Any(above)) continue;
          for (int l = 0; l < lanes; ++l) {
            if (above[l]) rejected->push_back(static_cast<int>(i0) + l);
          }
        }
      }
    }
  }
}

}  // namespace

void RejectFeetOfObjects(const SweepSetup& s, const std::vector<int>& candidates,
                         LabelGrid& labels) {
  const int width = s.scan->width;
  for (int i : candidates) {
    if (SlopeLabelAbove(s, i / width, i % width) != PointLabel::kFloor) {
      labels[i] = PointLabel::kObject;
    }
  }
}

void RejectAboveGroundPlanes(const SweepSetup& s, const FloorLabeller::Params::GroundPlanes& p,
                             LabelGrid& labels) {
  const Scan& scan = *s.scan;
  const int width = scan.width, height = scan.height;
  const int tr = p.tile_rows, tc = std::max(p.tile_cols, 1);
  const int ty = (height + tr - 1) / tr, tx = (width + tc - 1) / tc;
  const size_t tiles = static_cast<size_t>(ty) * tx;
  // Tile column of each column, padded to whole lane groups.
  std::vector<int32_t> col_tile((width + kLanes - 1) / kLanes * kLanes + kLanes, -1);
  for (int c = 0; c < width; ++c) col_tile[c] = c / tc;
  std::vector<LaneSums> acc(tiles);
  std::vector<Plane> planes(tiles);
  // Planes from the sums of each tile and its 8 neighbours.
  auto fit_all = [&] {
    std::vector<PlaneSums> sums(tiles);
    for (size_t t = 0; t < tiles; ++t) sums[t] = acc[t].Total();
    for (int a = 0; a < ty; ++a) {
      for (int b = 0; b < tx; ++b) {
        PlaneSums n;
        for (int da = std::max(a - 1, 0); da <= std::min(a + 1, ty - 1); ++da) {
          for (int db = std::max(b - 1, 0); db <= std::min(b + 1, tx - 1); ++db) {
            n.Add(sums[static_cast<size_t>(da) * tx + db]);
          }
        }
        planes[static_cast<size_t>(a) * tx + b] = Fit(n, p.min_points, p.max_gradient);
      }
    }
  };
  const float band = static_cast<float>(p.max_residual_m);
  PlanePass(s, labels, tr, col_tile, tx, 0, acc, planes, band, nullptr);
  fit_all();
  // Refit without the points outside the band around their tile's first plane.
  std::fill(acc.begin(), acc.end(), LaneSums{});
  PlanePass(s, labels, tr, col_tile, tx, 1, acc, planes, band, nullptr);
  fit_all();
  std::vector<int> rejected;
  PlanePass(s, labels, tr, col_tile, tx, 2, acc, planes, band, &rejected);
  for (int i : rejected) labels[i] = PointLabel::kObject;
}

void RejectLowCeiling(const SweepSetup& s, double min_height_m, LabelGrid& labels) {
  const Scan& scan = *s.scan;
  const int n = scan.size();
  // The floor's height: the median over every 8th floor point (a few thousand of them).
  std::vector<float> floor_heights;
  int seen = 0;
  for (int i = 0; i < n; ++i) {
    if (labels[i] == PointLabel::kFloor && (seen++ & 7) == 0) {
      floor_heights.push_back(Height(s, scan.points[i]));
    }
  }
  float lowest = 0.0f;  // a ceiling lies above the scanner
  if (!floor_heights.empty()) {
    auto mid = floor_heights.begin() + static_cast<std::ptrdiff_t>(floor_heights.size() / 2);
    std::nth_element(floor_heights.begin(), mid, floor_heights.end());
    lowest = std::max(lowest, *mid + static_cast<float>(min_height_m));
  }
  for (int i = 0; i < n; ++i) {
    if (labels[i] == PointLabel::kCeiling && Height(s, scan.points[i]) < lowest) {
      labels[i] = PointLabel::kObject;
    }
  }
}

void RejectNoiseLabels(const Scan& scan, int window, LabelGrid& labels) {
  const int width = scan.width, height = scan.height;
  // Sweeps are columns of a row-major grid: they are gathered kBlock at a time, a row of
  // the block per cache line, each into its valid cells (bottom first) and their
  // object flags; a sweep is then decided on its own, on the labels before any flip.
  constexpr int kBlock = 32;
  std::vector<int> cells(static_cast<size_t>(kBlock) * height);
  std::vector<uint8_t> object(cells.size());
  std::vector<int> count(kBlock), objects_upto(static_cast<size_t>(height) + 1);
  std::vector<int> flip;
  for (int c0 = 0; c0 < width; c0 += kBlock) {
    const int block = std::min(kBlock, width - c0);
    std::fill(count.begin(), count.begin() + block, 0);
    for (int row = 0; row < height; ++row) {
      const int row_start = row * width + c0;
      const PointLabel* l = &labels[static_cast<size_t>(row_start)];
      for (int k = 0; k < block; ++k) {
        if (l[k] == PointLabel::kInvalid) continue;
        const size_t slot = static_cast<size_t>(k) * height + count[k]++;
        cells[slot] = row_start + k;
        object[slot] = l[k] == PointLabel::kObject;
      }
    }
    flip.clear();
    for (int k = 0; k < block; ++k) {
      const int n = count[k];
      const int* cell = &cells[static_cast<size_t>(k) * height];
      const uint8_t* is_object = &object[static_cast<size_t>(k) * height];
      objects_upto[0] = 0;
      for (int t = 0; t < n; ++t) objects_upto[t + 1] = objects_upto[t] + is_object[t];
      for (int t = 0; t < n; ++t) {
        if (is_object[t]) continue;
        const int lo = std::max(0, t - window), hi = std::min(n, t + 1 + window);
        const int objects_below = objects_upto[t] - objects_upto[lo];
        const int objects_above = objects_upto[hi] - objects_upto[t + 1];
        if (2 * objects_below > t - lo && 2 * objects_above > hi - (t + 1)) flip.push_back(cell[t]);
      }
    }
    for (const int i : flip) labels[static_cast<size_t>(i)] = PointLabel::kObject;
  }
}

}  // namespace silhouette::internal
