#include "silhouette/scan/organizer.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <optional>
#include <string>

#include "silhouette/scan/organizer_analysis.h"

namespace silhouette {
namespace {

using internal::AnalyseList;
using internal::BlockF;
using internal::Elevation;
using internal::kBlock;
using internal::kPiF;
using internal::kTwoPi;
using internal::ListAnalysis;
using internal::Median;
using internal::Sampler;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
// ConvertOpticalToRep103: orientations this close to identity count as "none known";
// text poses written as "1 0 0 0" are exact, and any real mounting differs by far more.
constexpr double kIdentityOrientationRad = 1e-9;

// Largest side chosen automatically; KITTI needs ~2000 columns, 4x that is ample.
constexpr int kMaxAutoSide = 8192;
// Fewer whole revolutions are not taken for a spinning lidar's rings.
constexpr int kMinRings = 4;
// Signed over absolute azimuth travel above which a list spins one way (a lidar).
constexpr double kMinSpinMonotony = 0.8;
// Each ring's median elevation is taken over about this many points of all rings.
constexpr size_t kRingSamples = 4096;

int ClampSide(double v) {
  if (!(v >= 1.0)) return 1;  // also NaN
  // Clamped before rounding: lround of a huge value (or inf) is undefined (found by
  // fuzz_read_kitti; fuzz/regressions/).
  if (v >= kMaxAutoSide) return kMaxAutoSide;
  return static_cast<int>(std::lround(v));
}

Scan EmptyGrid(int width, int height) {
  Scan s;
  s.width = width;
  s.height = height;
  const size_t cells = static_cast<size_t>(width) * static_cast<size_t>(height);
  s.points.assign(cells, Eigen::Vector3f::Constant(kNaN));
  s.valid.assign(cells, 0);
  return s;
}

bool Usable(const Eigen::Vector3f& p) { return p.allFinite() && p.squaredNorm() > 0.0f; }

// Equal-length sweeps separated by jumps: the list is a grid as the scanner wrote it.
std::optional<Scan> TrySweeps(const std::vector<Eigen::Vector3f>& points, const ListAnalysis& a,
                              std::vector<int>* cell_of_point) {
  const int64_t n = static_cast<int64_t>(points.size());
  if (!a.ordered || n > ScanOrganizer::kMaxGridCells) return std::nullopt;
  // A new sweep starts somewhere in [lo, hi]: after the last usable point before the
  // jump, at or before the first one after it (unusable points between are ambiguous).
  std::vector<std::pair<int64_t, int64_t>> bounds;
  for (size_t k = 1; k < a.usable.size(); ++k) {
    if (a.IsJump(k)) bounds.emplace_back(a.usable[k - 1] + 1, a.usable[k]);
  }
  if (bounds.empty()) return std::nullopt;
  std::vector<float> gaps;
  for (size_t b = 1; b < bounds.size(); ++b) {
    gaps.push_back(static_cast<float>(bounds[b].second - bounds[b - 1].second));
  }
  const int64_t candidates[] = {bounds[0].second, static_cast<int64_t>(std::llround(Median(gaps)))};
  for (int64_t len : candidates) {
    if (len < 2 || n % len != 0 || n / len < 2) continue;
    const int64_t sweeps = n / len;
    bool consistent = true;
    for (const auto& [lo, hi] : bounds) {
      const int64_t m = (lo + len - 1) / len * len;  // first multiple of len >= lo
      if (m > hi) {
        consistent = false;
        break;
      }
    }
    // Most sweep ends must show as jumps, or equal lengths could be a coincidence.
    if (!consistent || static_cast<int64_t>(bounds.size()) * 2 < sweeps - 1) continue;

    const bool by_row = a.horizontal;
    Scan s = by_row ? EmptyGrid(static_cast<int>(len), static_cast<int>(sweeps))
                    : EmptyGrid(static_cast<int>(sweeps), static_cast<int>(len));
    for (int64_t i = 0; i < n; ++i) {
      const int64_t sweep = i / len, along = i % len;
      const int64_t cell = by_row ? i : along * sweeps + sweep;
      if (!Usable(points[i])) continue;
      s.points[cell] = points[i];
      s.valid[cell] = 1;
      if (cell_of_point) (*cell_of_point)[i] = static_cast<int>(cell);
    }
    if (OrientRowsUpward(s) && cell_of_point) FlipCellRows(s.width, s.height, *cell_of_point);
    return s;
  }
  return std::nullopt;
}

// Spinning lidar: rows are whole revolutions of the list (rings), ranked by median
// elevation. Each usable point's row is row_of_ring[ring[k]].
struct RingRows {
  std::vector<int> ring;
  std::vector<int> row_of_ring;
  int rows = 0;
};
std::optional<RingRows> TryRings(const ListAnalysis& a) {
  if (!a.ordered || !a.horizontal || a.median_abs_daz <= 0) return std::nullopt;
  const size_t n = a.usable.size();
  // Signed and absolute azimuth travel (float within a block, double across).
  double total = 0, travel = 0;
  for (size_t k0 = 0; k0 < n; k0 += kBlock) {
    const auto d =
        Eigen::Map<const Eigen::ArrayXf>(a.daz.data() + k0, std::min<size_t>(kBlock, n - k0));
    total += d.sum();
    travel += d.abs().sum();
  }
  if (std::abs(total) < kMinRings * kTwoPi || std::abs(total) < kMinSpinMonotony * travel) {
    return std::nullopt;
  }
  const double sign = total > 0 ? 1.0 : -1.0;
  // The stream is cut into rings at one fixed azimuth, the seam: the middle of the
  // widest empty sector when there is one (KITTI: the few degrees where each ring
  // ends and the next starts), else half a step before the list's first entry, as
  // drivers start the list with a ring (unusable leading entries count as steps). A
  // fixed seam does not drift when rings lose their first points.
  const double step = a.median_abs_daz;
  const double widest = kTwoPi - a.az_extent;
  const double seam = widest >= 2.0 * step ? a.az_start - 0.5 * widest
                                           : a.az[0] - sign * (a.usable[0] + 0.5) * step;
  // Ring k is the number of times the list has passed the seam in the spin direction
  // (less those back), from its first point on, clamped to >= 0: in the azimuth past
  // the seam, off = sign * (az - seam) mod 2 pi, a pass forward is a step that moves
  // forward (|step| < pi) and wraps off to a smaller value, one back the reverse. Each
  // ring's median elevation is taken over a sample of the list's points and each
  // ring's first (short rings are ranked too), through its tangent z / hypot(x, y),
  // which is monotone in it.
  RingRows out;
  std::vector<int>& ring = out.ring;
  ring.assign(n, 0);
  std::vector<size_t> first_of = {0};  // each ring's first point
  const float fsign = static_cast<float>(sign), fseam = static_cast<float>(seam);
  const float turn = 2.0f * kPiF;
  float last_off = 0.0f;
  int turns = 0, last = 0;
  for (size_t k0 = 0; k0 < n; k0 += kBlock) {
    const int m = static_cast<int>(std::min<size_t>(kBlock, n - k0));
    BlockF off = (Eigen::Map<const Eigen::ArrayXf>(a.az.data() + k0, m) - fseam) * fsign;
    off -= turn * (off / turn).floor();
    const BlockF forward = Eigen::Map<const Eigen::ArrayXf>(a.daz.data() + k0, m) * fsign;
    for (int j = 0; j < m; ++j) {
      if (k0 + j > 0) {
        turns +=
            (off[j] < last_off && forward[j] > 0.0f) - (off[j] > last_off && forward[j] < 0.0f);
      }
      last_off = off[j];
      const int r = std::max(turns, 0);
      ring[k0 + j] = r;
      if (r > last) {  // r moves by at most one: every ring up to `last` has been seen
        last = r;
        first_of.push_back(k0 + j);
      }
    }
    if (last >= kMaxAutoSide) return std::nullopt;
  }
  Sampler sampler(n, kRingSamples);
  std::vector<uint8_t> sampled(last + 1, 0);
  std::vector<std::pair<int, float>> samples;
  samples.reserve(sampler.Expected(n) + last + 1);
  auto sample = [&](size_t k) {
    sampled[ring[k]] = 1;
    const Eigen::Vector3f& p = a.Point(k);
    samples.emplace_back(ring[k], p.z() / std::sqrt(p.x() * p.x() + p.y() * p.y()));
  };
  for (size_t k = 0; k < n; k += sampler.Gap()) sample(k);
  for (int r = 0; r <= last; ++r) {
    if (!sampled[r]) sample(first_of[r]);
  }
  std::vector<size_t> begin(last + 2, 0);
  for (const auto& [r, e] : samples) ++begin[r + 1];
  for (int r = 0; r <= last; ++r) begin[r + 1] += begin[r];
  std::vector<float> el(samples.size());
  std::vector<size_t> fill(begin.begin(), begin.end() - 1);
  for (const auto& [r, e] : samples) el[fill[r]++] = e;
  // Rows are the non-empty rings by rising median elevation.
  std::vector<std::pair<double, int>> order;
  std::vector<float> one;
  for (int r = 0; r <= last; ++r) {
    if (begin[r + 1] == begin[r]) continue;
    one.assign(el.begin() + static_cast<std::ptrdiff_t>(begin[r]),
               el.begin() + static_cast<std::ptrdiff_t>(begin[r + 1]));
    order.emplace_back(Median(one), r);
  }
  std::stable_sort(order.begin(), order.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  out.rows = static_cast<int>(order.size());
  out.row_of_ring.assign(last + 1, 0);
  for (int i = 0; i < out.rows; ++i) out.row_of_ring[order[i].second] = i;
  return out;
}

}  // namespace

Status ScanOrganizer::Params::Validate() const {
  if (columns < 0) {
    return Status::InvalidArgument("ScanOrganizer.columns: must be >= 0, got " +
                                   std::to_string(columns));
  }
  if (rows < 0) {
    return Status::InvalidArgument("ScanOrganizer.rows: must be >= 0, got " + std::to_string(rows));
  }
  if (static_cast<int64_t>(columns) * rows > kMaxGridCells) {
    return Status::InvalidArgument("ScanOrganizer.columns*rows: " + std::to_string(columns) +
                                   " x " + std::to_string(rows) + " exceeds " +
                                   std::to_string(kMaxGridCells) + " cells");
  }
  return Status::Ok();
}

Result<Scan> ScanOrganizer::Organize(const std::vector<Eigen::Vector3f>& points,
                                     std::vector<int>* cell_of_point) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  if (points.size() > static_cast<size_t>(INT_MAX)) {
    return Status::InvalidArgument("ScanOrganizer: " + std::to_string(points.size()) +
                                   " points exceed the int index range");
  }
  if (cell_of_point) cell_of_point->assign(points.size(), -1);
  const ListAnalysis a = AnalyseList(points);
  const size_t n = a.usable.size();
  if (n == 0) {
    return Status::InvalidArgument("ScanOrganizer: no finite non-zero point among " +
                                   std::to_string(points.size()));
  }
  const bool automatic = params_.columns == 0 && params_.rows == 0;
  if (automatic) {
    if (std::optional<Scan> s = TrySweeps(points, a, cell_of_point)) return std::move(*s);
  }
  std::optional<RingRows> rings;
  if (params_.rows == 0) rings = TryRings(a);

  const double nd = static_cast<double>(n);
  const double el_extent = a.el_max - a.el_min;
  int cols = params_.columns, rows = params_.rows;
  if (rings) {
    rows = rings->rows;
    if (cols == 0) cols = ClampSide(a.az_extent / a.median_abs_daz + 1);
  } else if (automatic) {
    if (a.ordered && a.horizontal && a.median_abs_daz > 0) {
      cols = ClampSide(a.az_extent / a.median_abs_daz + 1);
      rows = ClampSide(nd / cols);
    } else if (a.ordered && !a.horizontal && a.median_abs_del > 0) {
      rows = ClampSide(el_extent / a.median_abs_del + 1);
      cols = a.median_sweep_advance > 0 ? ClampSide(a.az_extent / a.median_sweep_advance + 1)
                                        : ClampSide(nd / rows);
    } else if (a.az_extent <= 1e-9 || el_extent <= 1e-9) {
      cols = a.az_extent <= 1e-9 ? 1 : ClampSide(nd);
      rows = el_extent <= 1e-9 ? 1 : ClampSide(nd);
    } else {
      // A cell holds about one point: cols / rows = az_extent / el_extent.
      const double aspect = a.az_extent / el_extent;
      cols = ClampSide(std::sqrt(nd * aspect));
      rows = ClampSide(nd / cols);
    }
  } else if (cols == 0) {
    cols = ClampSide(nd / rows);
  } else if (rows == 0) {
    rows = ClampSide(nd / cols);
  }
  // Automatic sizes never exceed a few cells per point (nor the global cap).
  const int64_t cap = std::min<int64_t>(kMaxGridCells, std::max<int64_t>(4 * int64_t(n), 1024));
  if (params_.columns == 0 && static_cast<int64_t>(cols) * rows > cap) {
    cols = std::max(1, static_cast<int>(cap / rows));
  }
  if (params_.rows == 0 && !rings && static_cast<int64_t>(cols) * rows > cap) {
    rows = std::max(1, static_cast<int>(cap / cols));
  }
  if (static_cast<int64_t>(cols) * rows > kMaxGridCells) {
    return Status::InvalidArgument("ScanOrganizer: grid " + std::to_string(cols) + " x " +
                                   std::to_string(rows) + " exceeds the cell cap");
  }

  // Each point's cell; the nearest point of a cell takes it (it occludes the others).
  Scan s = EmptyGrid(cols, rows);
  // Columns a block at a time: the azimuth offset from az_start in [0, 2 pi), scaled;
  // offsets are >= 0, so rounding is the truncation of offset + 0.5.
  const float col_scale = a.az_extent > 1e-9 ? static_cast<float>((cols - 1) / a.az_extent) : 0;
  const double row_scale = el_extent > 1e-9 ? (rows - 1) / el_extent : 0.0;
  const float start = static_cast<float>(a.az_start), turn = 2.0f * kPiF;
  Eigen::Array<int, Eigen::Dynamic, 1, 0, kBlock, 1> col;
  // Raw pointers: stores through them cannot alias the vectors' own fields.
  const Eigen::Vector3f* in = points.data();
  const int* usable = a.usable.data();
  const int* ring = rings ? rings->ring.data() : nullptr;
  const int* row_of_ring = rings ? rings->row_of_ring.data() : nullptr;
  int* cell_out = cell_of_point ? cell_of_point->data() : nullptr;
  Eigen::Vector3f* grid = s.points.data();
  uint8_t* valid = s.valid.data();
  for (size_t k0 = 0; k0 < n; k0 += kBlock) {
    const int m = static_cast<int>(std::min<size_t>(kBlock, n - k0));
    BlockF offset = Eigen::Map<const Eigen::ArrayXf>(a.az.data() + k0, m) - start;
    offset = (offset < 0.0f).select(offset + turn, offset);
    offset = (offset >= turn).select(offset - turn, offset);
    // Clamped before the cast: an offset that float rounding wrapped to ~2 pi over a
    // near-zero extent scales past INT_MAX, and the cast of that is undefined (it gave a
    // negative cell; found by fuzz_read_ply).
    col = (offset * col_scale + 0.5f).min(static_cast<float>(cols - 1)).max(0.0f).cast<int>();
    for (int j = 0; j < m; ++j) {
      const size_t k = k0 + j;
      const Eigen::Vector3f& p = in[usable[k]];
      const int row = ring
                          ? row_of_ring[ring[k]]
                          : static_cast<int>(std::clamp((Elevation(p) - a.el_min) * row_scale + 0.5,
                                                        0.0, static_cast<double>(rows - 1)));
      const int cell = row * cols + col[j];
      if (cell_out) cell_out[usable[k]] = cell;
      if (!valid[cell] || p.squaredNorm() < grid[cell].squaredNorm()) {
        grid[cell] = p;
        valid[cell] = 1;
      }
    }
  }
  return s;
}

bool OrientRowsUpward(Scan& scan) {
  if (scan.width <= 0 || scan.height < 2) return false;
  const size_t w = static_cast<size_t>(scan.width);
  const size_t cells = w * static_cast<size_t>(scan.height);
  if (scan.points.size() != cells || scan.valid.size() != cells) return false;
  // Least-squares slope of the rows' mean elevation over the row index.
  double sr = 0, se = 0, sre = 0;
  int used = 0;
  for (int r = 0; r < scan.height; ++r) {
    double sum = 0;
    int count = 0;
    for (size_t c = 0; c < w; ++c) {
      const size_t i = r * w + c;
      const Eigen::Vector3f& p = scan.points[i];
      if (!scan.valid[i] || !p.allFinite()) continue;
      sum += std::atan2(static_cast<double>(p.z()), std::hypot(double(p.x()), double(p.y())));
      ++count;
    }
    if (count == 0) continue;
    const double e = sum / count;
    sr += r;
    se += e;
    sre += r * e;
    ++used;
  }
  if (used < 2) return false;
  const double slope_numerator = sre - sr * se / used;
  if (!(slope_numerator < 0)) return false;
  for (int top = 0, bottom = scan.height - 1; top < bottom; ++top, --bottom) {
    std::swap_ranges(scan.points.begin() + top * w, scan.points.begin() + (top + 1) * w,
                     scan.points.begin() + bottom * w);
    std::swap_ranges(scan.valid.begin() + top * w, scan.valid.begin() + (top + 1) * w,
                     scan.valid.begin() + bottom * w);
  }
  return true;
}

std::vector<int> StoredGridCells(int width, int height, bool rows_flipped) {
  std::vector<int> cells(static_cast<size_t>(width) * static_cast<size_t>(height));
  for (size_t i = 0; i < cells.size(); ++i) cells[i] = static_cast<int>(i);
  if (rows_flipped) FlipCellRows(width, height, cells);
  return cells;
}

void FlipCellRows(int width, int height, std::vector<int>& cells) {
  for (int& cell : cells) {
    if (cell >= 0) cell = (height - 1 - cell / width) * width + cell % width;
  }
}

Scan ConvertOpticalToRep103(Scan scan, std::vector<int>* cells) {
  for (Eigen::Vector3f& p : scan.points) p = Eigen::Vector3f(p.z(), -p.x(), -p.y());
  Eigen::Matrix3d rep103_from_optical;
  rep103_from_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Quaterniond optical_from_rep103(rep103_from_optical.transpose());
  // An identity orientation means none is known (PCD's default VIEWPOINT): the world
  // would be the optical frame itself, z forward, and levelling by it would tilt the
  // cloud by 90 deg. The REP-103 sensor frame is taken as level instead.
  // A non-finite or zero quaternion is composed (and stays invalid for Scan::Validate)
  // rather than taken as identity.
  const Eigen::Quaterniond stored = scan.pose.orientation;
  const bool none_known =
      stored.norm() > 1e-6 &&
      stored.angularDistance(Eigen::Quaterniond::Identity()) <= kIdentityOrientationRad;
  scan.pose.orientation = none_known ? Eigen::Quaterniond::Identity()
                                     : (stored.normalized() * optical_from_rep103).normalized();
  if (OrientRowsUpward(scan) && cells) FlipCellRows(scan.width, scan.height, *cells);
  return scan;
}

}  // namespace silhouette
