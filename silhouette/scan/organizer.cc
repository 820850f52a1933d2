#include "silhouette/scan/organizer.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string>

namespace silhouette {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Largest side chosen automatically; KITTI needs ~2000 columns, 4x that is ample.
constexpr int kMaxAutoSide = 8192;
// Successive points farther apart than this, and than kJumpFactor median steps, belong
// to different sweeps (3DTK example scans: 0.5 deg steps, 179.5 deg between lines).
constexpr double kMinSweepJumpRad = 5.0 * kPi / 180.0;
constexpr double kJumpFactor = 10.0;
// Fewer whole revolutions are not taken for a spinning lidar's rings.
constexpr int kMinRings = 4;
// Signed over absolute azimuth travel above which a list spins one way (a lidar).
constexpr double kMinSpinMonotony = 0.8;
// A list is in scan order when its median step between successive points is within
// this factor of the spacing of a uniformly filled grid over the same solid angle;
// shuffled lists have steps of the order of the whole extent.
constexpr double kOrderedFactor = 4.0;

struct Polar {
  double az = 0, el = 0, range = 0;
  Eigen::Vector3d unit;
};

double Median(std::vector<double>& v) {
  if (v.empty()) return 0.0;
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

int ClampSide(double v) {
  if (!(v >= 1.0)) return 1;  // also NaN
  return static_cast<int>(std::min<double>(std::lround(v), kMaxAutoSide));
}

// What the organizer needs to know about a point list, computed once.
struct Analysis {
  std::vector<int> usable;   // list indices of finite, non-zero points, in order
  std::vector<Polar> polar;  // per usable point
  std::vector<double> step;  // step[k]: angle between usable k-1 and k (step[0] = 0)
  std::vector<double> daz;   // signed azimuth change, wrapped to [-pi, pi]
  double az_start = 0;       // azimuth just after the widest empty sector
  double az_extent = 0;      // every azimuth lies in [az_start, az_start + az_extent]
  double el_min = 0, el_max = 0;
  double median_step = 0;
  double median_abs_daz = 0;  // over steps below the sweep jump
  double median_abs_del = 0;
  // Vertical sweeps: median azimuth advance where the azimuth moves at all (between
  // sweeps); 0 when fewer than two such steps.
  double median_sweep_advance = 0;
  double jump_rad = 0;  // sweep separation threshold between neighbours in the list

  // A jump separates sweeps when the step exceeds jump_rad plus what the unusable
  // points skipped between the two could account for (missing returns, 2x margin).
  bool IsJump(size_t k) const {
    const double skipped = static_cast<double>(usable[k] - usable[k - 1] - 1);
    return step[k] > jump_rad + 2.0 * skipped * median_step;
  }
  bool ordered = false;
  bool horizontal = true;  // successive points move more across than up or down

  // Azimuth measured from az_start, in [0, 2 pi).
  double AzOffset(double az) const {
    double d = az - az_start;
    if (d < 0) d += kTwoPi;
    if (d >= kTwoPi) d -= kTwoPi;
    return d;
  }
};

Analysis Analyse(const std::vector<Eigen::Vector3f>& points) {
  Analysis a;
  a.usable.reserve(points.size());
  a.polar.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p = points[i].cast<double>();
    if (!p.allFinite()) continue;
    const double r = p.norm();
    if (!(r > 0.0)) continue;
    Polar q;
    q.az = std::atan2(p.y(), p.x());
    q.el = std::atan2(p.z(), std::hypot(p.x(), p.y()));
    q.range = r;
    q.unit = p / r;
    a.usable.push_back(static_cast<int>(i));
    a.polar.push_back(q);
  }
  const size_t n = a.usable.size();
  if (n == 0) return a;

  // Azimuth extent: the complement of the widest empty sector, so a scan whose gap
  // lies behind the scanner (azimuths near +-pi) is not stretched over the circle.
  std::vector<double> az(n);
  for (size_t k = 0; k < n; ++k) az[k] = a.polar[k].az;
  std::sort(az.begin(), az.end());
  double widest = az.front() + kTwoPi - az.back();
  a.az_start = az.front();
  for (size_t k = 1; k < n; ++k) {
    if (az[k] - az[k - 1] > widest) {
      widest = az[k] - az[k - 1];
      a.az_start = az[k];
    }
  }
  a.az_extent = std::max(0.0, kTwoPi - widest);
  a.el_min = a.el_max = a.polar[0].el;
  for (const Polar& q : a.polar) {
    a.el_min = std::min(a.el_min, q.el);
    a.el_max = std::max(a.el_max, q.el);
  }

  a.step.assign(n, 0.0);
  a.daz.assign(n, 0.0);
  std::vector<double> steps;
  steps.reserve(n);
  for (size_t k = 1; k < n; ++k) {
    const Polar& p = a.polar[k - 1];
    const Polar& q = a.polar[k];
    a.step[k] = std::atan2(p.unit.cross(q.unit).norm(), p.unit.dot(q.unit));
    a.daz[k] = std::remainder(q.az - p.az, kTwoPi);
    if (a.step[k] > 1e-9) steps.push_back(a.step[k]);
  }
  a.median_step = Median(steps);
  a.jump_rad = std::max(kMinSweepJumpRad, kJumpFactor * a.median_step);

  std::vector<double> daz_abs, daz_across, del_abs;
  daz_abs.reserve(n);
  daz_across.reserve(n);
  del_abs.reserve(n);
  for (size_t k = 1; k < n; ++k) {
    if (a.step[k] <= 1e-9 || a.step[k] > a.jump_rad) continue;
    const double mid_el = 0.5 * (a.polar[k - 1].el + a.polar[k].el);
    daz_abs.push_back(std::abs(a.daz[k]));
    daz_across.push_back(std::abs(a.daz[k]) * std::cos(mid_el));
    del_abs.push_back(std::abs(a.polar[k].el - a.polar[k - 1].el));
  }
  a.median_abs_daz = Median(daz_abs);
  std::vector<double> advances;
  for (size_t k = 1; k < n; ++k) {
    if (std::abs(a.daz[k]) > 0.25 * a.median_step) advances.push_back(std::abs(a.daz[k]));
  }
  if (advances.size() >= 2) a.median_sweep_advance = Median(advances);
  a.median_abs_del = Median(del_abs);
  a.horizontal = Median(daz_across) >= a.median_abs_del;

  const double solid_angle = a.az_extent * (std::sin(a.el_max) - std::sin(a.el_min));
  const double uniform_spacing = std::sqrt(std::max(solid_angle, 0.0) / static_cast<double>(n));
  a.ordered = n >= 3 && a.median_step > 0 && a.median_step <= kOrderedFactor * uniform_spacing;
  return a;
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
std::optional<Scan> TrySweeps(const std::vector<Eigen::Vector3f>& points, const Analysis& a) {
  const int64_t n = static_cast<int64_t>(points.size());
  if (!a.ordered || n > ScanOrganizer::kMaxGridCells) return std::nullopt;
  // A new sweep starts somewhere in [lo, hi]: after the last usable point before the
  // jump, at or before the first one after it (unusable points between are ambiguous).
  std::vector<std::pair<int64_t, int64_t>> bounds;
  for (size_t k = 1; k < a.usable.size(); ++k) {
    if (a.IsJump(k)) bounds.emplace_back(a.usable[k - 1] + 1, a.usable[k]);
  }
  if (bounds.empty()) return std::nullopt;
  std::vector<double> gaps;
  for (size_t b = 1; b < bounds.size(); ++b) {
    gaps.push_back(static_cast<double>(bounds[b].second - bounds[b - 1].second));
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
    }
    OrientRowsUpward(s);
    return s;
  }
  return std::nullopt;
}

// Spinning lidar: rows are whole revolutions of the list, ranked by median elevation.
// Returns the row of each usable point and the row count, or nullopt.
std::optional<std::pair<std::vector<int>, int>> TryRings(const Analysis& a) {
  if (!a.ordered || !a.horizontal || a.median_abs_daz <= 0) return std::nullopt;
  double total = 0, travel = 0;
  for (double d : a.daz) {
    total += d;
    travel += std::abs(d);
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
                                           : a.polar[0].az - sign * (a.usable[0] + 0.5) * step;
  // In v = sign * unwrapped azimuth (rising), the seam just at or below the first point.
  const double v0 = sign * a.polar[0].az;
  const double lead = std::fmod(std::fmod(v0 - sign * seam, kTwoPi) + kTwoPi, kTwoPi);
  const double v_seam = v0 - lead;
  std::vector<int> ring(a.usable.size(), 0);
  double unwrapped = a.polar[0].az;
  int last = 0;
  for (size_t k = 0; k < a.usable.size(); ++k) {
    if (k > 0) unwrapped += a.daz[k];
    const double turns = std::floor((sign * unwrapped - v_seam) / kTwoPi);
    ring[k] = static_cast<int>(std::clamp(turns, 0.0, static_cast<double>(kMaxAutoSide)));
    last = std::max(last, ring[k]);
  }
  if (last + 1 > kMaxAutoSide) return std::nullopt;
  std::vector<std::vector<double>> el(last + 1);
  for (size_t k = 0; k < ring.size(); ++k) el[ring[k]].push_back(a.polar[k].el);
  // Rows are the non-empty rings by rising median elevation.
  std::vector<std::pair<double, int>> order;
  for (int r = 0; r <= last; ++r) {
    if (!el[r].empty()) order.emplace_back(Median(el[r]), r);
  }
  std::stable_sort(order.begin(), order.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  const int rings = static_cast<int>(order.size());
  std::vector<int> rank(last + 1, 0);
  for (int i = 0; i < rings; ++i) rank[order[i].second] = i;
  for (int& r : ring) r = rank[r];
  return std::make_pair(std::move(ring), rings);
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

Result<Scan> ScanOrganizer::Organize(const std::vector<Eigen::Vector3f>& points) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  if (points.size() > static_cast<size_t>(INT_MAX)) {
    return Status::InvalidArgument("ScanOrganizer: " + std::to_string(points.size()) +
                                   " points exceed the int index range");
  }
  const Analysis a = Analyse(points);
  const size_t n = a.usable.size();
  if (n == 0) {
    return Status::InvalidArgument("ScanOrganizer: no finite non-zero point among " +
                                   std::to_string(points.size()));
  }
  const bool automatic = params_.columns == 0 && params_.rows == 0;
  if (automatic) {
    if (std::optional<Scan> s = TrySweeps(points, a)) return std::move(*s);
  }
  std::optional<std::pair<std::vector<int>, int>> rings;
  if (params_.rows == 0) rings = TryRings(a);

  const double nd = static_cast<double>(n);
  const double el_extent = a.el_max - a.el_min;
  int cols = params_.columns, rows = params_.rows;
  if (rings) {
    rows = rings->second;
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

  Scan s = EmptyGrid(cols, rows);
  std::vector<double> nearest(static_cast<size_t>(cols) * rows,
                              std::numeric_limits<double>::infinity());
  for (size_t k = 0; k < n; ++k) {
    const Polar& q = a.polar[k];
    int col = 0, row = 0;
    if (a.az_extent > 1e-9) {
      col = static_cast<int>(std::lround(a.AzOffset(q.az) / a.az_extent * (cols - 1)));
      col = std::clamp(col, 0, cols - 1);
    }
    if (rings) {
      row = rings->first[k];
    } else if (el_extent > 1e-9) {
      row = static_cast<int>(std::lround((q.el - a.el_min) / el_extent * (rows - 1)));
      row = std::clamp(row, 0, rows - 1);
    }
    const int cell = s.Index(row, col);
    if (q.range < nearest[cell]) {
      nearest[cell] = q.range;
      s.points[cell] = points[a.usable[k]];
      s.valid[cell] = 1;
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

Scan ConvertOpticalToRep103(Scan scan) {
  for (Eigen::Vector3f& p : scan.points) p = Eigen::Vector3f(p.z(), -p.x(), -p.y());
  Eigen::Matrix3d rep103_from_optical;
  rep103_from_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Quaterniond optical_from_rep103(rep103_from_optical.transpose());
  scan.pose.orientation = (scan.pose.orientation.normalized() * optical_from_rep103).normalized();
  OrientRowsUpward(scan);
  return scan;
}

}  // namespace silhouette
