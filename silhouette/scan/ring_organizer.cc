#include "silhouette/scan/ring_organizer.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <numeric>
#include <string>
#include <utility>

#include "silhouette/scan/organizer.h"
#include "silhouette/scan/organizer_analysis.h"
#include "silhouette/scan/ring_viewpoint.h"

namespace silhouette {
namespace {

using internal::Atan2;
using internal::kPiF;
using internal::Median;

// Azimuth histogram bins for finding the widest empty sector (0.09 deg each: finer
// than any lidar's field-of-view edge matters, coarse enough to be a few us).
constexpr int kAzimuthBins = 4096;
// Largest side chosen from the azimuth step (ScanOrganizer's: 4x KITTI's ~2000).
constexpr int kMaxAutoColumns = 8192;
// Automatic columns also fit the crowded stretches of a ring: where its points come
// closer in azimuth than the median step (a list in a frame other than the sensor's:
// Argoverse 2's ego frame crowds the near returns ahead), one firing per column would
// push them along the row, there up to 145 columns (29 deg) off their azimuth. Windows
// of this many steps (~3 deg of a 0.2 deg lidar: wide enough that one dual return
// barely moves a window's need) ...
constexpr int kDensityWindow = 16;
// ... of which this share must fit: on those sweeps 2340 columns instead of 1820, the
// worst point 17 columns (2.7 deg) off; 0.95 gives 2900 columns (53% of the cells
// filled) for 1.4 deg. In a sensor's own frame the windows agree with the step ...
constexpr double kDensityQuantile = 0.9;
// ... within this many times the step's columns (a bound on the empty cells).
constexpr int64_t kMaxDensityFactor = 2;

// One usable point: its list index, its ring's slot and its angles from the viewpoint.
struct RingPoint {
  int index;
  int slot;
  float offset;     // azimuth past the seam, [0, 2 pi) (first the azimuth itself)
  float elevation;  // radians
};

// Columns for each of a ring's points, given in azimuth order with their azimuth's
// column `target` (non-decreasing), all distinct and in [0, cols): least squares over
// the shifts col - target, subject to col_i >= col_{i-1} + 1, solved as isotonic
// regression of target_i - i (pool adjacent violators), then rounded and clamped.
// Requires target.size() <= cols.
void PlaceInOrder(const std::vector<int>& target, int cols, std::vector<int>* col) {
  const int n = static_cast<int>(target.size());
  struct Block {
    double sum;
    int count;
    double Mean() const { return sum / count; }
  };
  std::vector<Block> blocks;
  blocks.reserve(n);
  for (int i = 0; i < n; ++i) {
    blocks.push_back({static_cast<double>(target[i] - i), 1});
    while (blocks.size() >= 2 && blocks[blocks.size() - 2].Mean() > blocks.back().Mean()) {
      blocks[blocks.size() - 2].sum += blocks.back().sum;
      blocks[blocks.size() - 2].count += blocks.back().count;
      blocks.pop_back();
    }
  }
  col->resize(n);
  int i = 0;
  for (const Block& b : blocks) {
    const int shift = static_cast<int>(std::lround(b.Mean()));
    for (int k = 0; k < b.count; ++k, ++i) (*col)[i] = i + shift;
  }
  for (i = 0; i < n; ++i) (*col)[i] = std::max((*col)[i], i == 0 ? 0 : (*col)[i - 1] + 1);
  for (i = n - 1; i >= 0; --i) {
    (*col)[i] = std::min((*col)[i], i == n - 1 ? cols - 1 : (*col)[i + 1] - 1);
  }
}

// The seam: the middle of the widest run of empty azimuth bins (circularly), so that a
// sensor with a limited field of view gets its columns over its sector only; for a
// full revolution, the middle of the least populated bin.
// `count`: the points per azimuth bin, kAzimuthBins from -pi.
float Seam(const std::vector<int>& count) {
  const float bin_width = 2.0f * kPiF / kAzimuthBins;
  int best_start = -1, best_length = 0;
  // Over two turns, so a run across the -pi/pi boundary is seen whole.
  for (int k = 0, run = 0; k < 2 * kAzimuthBins; ++k) {
    run = count[k % kAzimuthBins] == 0 ? run + 1 : 0;
    if (run > best_length && run <= kAzimuthBins) {
      best_length = run;
      best_start = k - run + 1;
    }
  }
  double middle_bin;
  if (best_length > 0) {
    middle_bin = best_start + 0.5 * best_length;
  } else {
    middle_bin = static_cast<double>(std::min_element(count.begin(), count.end()) - count.begin());
    middle_bin += 0.5;
  }
  return static_cast<float>(-std::numbers::pi + std::fmod(middle_bin, kAzimuthBins) * bin_width);
}

int ClampColumns(double v) {
  if (!(v >= 1.0)) return 1;  // also NaN
  if (v >= kMaxAutoColumns) return kMaxAutoColumns;
  return static_cast<int>(std::lround(v));
}

}  // namespace

Status RingOrganizer::Params::Validate() const {
  if (columns < 0) {
    return Status::InvalidArgument("RingOrganizer.columns: must be >= 0, got " +
                                   std::to_string(columns));
  }
  if (!viewpoint.allFinite()) {
    return Status::InvalidArgument("RingOrganizer.viewpoint: must be finite");
  }
  if (Status fit = viewpoint_fit.Validate(); !fit.ok()) {
    return Status(fit.code(), "RingOrganizer.viewpoint_fit." + fit.message());
  }
  return Status::Ok();
}

Result<Scan> RingOrganizer::Organize(const std::vector<Eigen::Vector3f>& points,
                                     const std::vector<int>& rings,
                                     std::vector<int>* cell_of_point) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  if (rings.size() != points.size()) {
    return Status::InvalidArgument("RingOrganizer: " + std::to_string(rings.size()) +
                                   " ring ids for " + std::to_string(points.size()) + " points");
  }
  if (points.size() > static_cast<size_t>(INT_MAX)) {
    return Status::InvalidArgument("RingOrganizer: " + std::to_string(points.size()) +
                                   " points exceed the int index range");
  }
  if (cell_of_point) cell_of_point->assign(points.size(), -1);
  Eigen::Vector3f viewpoint = params_.viewpoint;
  if (params_.estimate_viewpoint && viewpoint.isZero()) {
    SILHOUETTE_ASSIGN_OR_RETURN(const RingViewpoint fit,
                                EstimateRingViewpoint(points, rings, params_.viewpoint_fit));
    viewpoint = fit.centre;
  }

  // Three passes, so that each point is written once (fresh memory costs page faults
  // that outweigh the arithmetic): count the usable points of each ring id, file them
  // ring by ring with their angles, then measure azimuths from the seam.
  auto usable_offset = [&](size_t i, Eigen::Vector3f* q) {
    const Eigen::Vector3f& p = points[i];
    if (!p.allFinite() || p.squaredNorm() == 0.0f) return false;
    *q = p - viewpoint;
    return q->allFinite();  // else overflowed: no angle to file it under
  };
  std::vector<int> count_of_id;  // grown to the largest id seen
  size_t usable = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const int id = rings[i];
    if (id < 0 || id > kMaxRingId) {
      return Status::InvalidArgument("rings[" + std::to_string(i) + "]: beam id " +
                                     std::to_string(id) + " outside [0, " +
                                     std::to_string(kMaxRingId) + "]");
    }
    Eigen::Vector3f q;
    if (!usable_offset(i, &q)) continue;
    if (id >= static_cast<int>(count_of_id.size())) count_of_id.resize(id + 1, 0);
    ++count_of_id[id];
    ++usable;
  }
  if (usable == 0) {
    return Status::InvalidArgument("RingOrganizer: no finite non-zero point among " +
                                   std::to_string(points.size()));
  }
  // Ring ids to dense slots in id order; begin[r]: ring r's first point in by_ring.
  std::vector<int> slot_of_id(count_of_id.size(), -1);
  std::vector<size_t> begin = {0};
  for (int id = 0; id < static_cast<int>(count_of_id.size()); ++id) {
    if (count_of_id[id] == 0) continue;
    slot_of_id[id] = static_cast<int>(begin.size() - 1);
    begin.push_back(begin.back() + count_of_id[id]);
  }
  const int ring_count = static_cast<int>(begin.size() - 1);
  if (ring_count > kMaxRings) {
    return Status::InvalidArgument("RingOrganizer: " + std::to_string(ring_count) +
                                   " distinct ring ids exceed " + std::to_string(kMaxRings));
  }
  // Not value-initialized: every element is written below.
  const std::unique_ptr<RingPoint[]> by_ring(new RingPoint[usable]);
  std::vector<int> azimuth_count(kAzimuthBins, 0);
  {
    std::vector<size_t> fill(begin.begin(), begin.end() - 1);
    const float bin_scale = kAzimuthBins / (2.0f * kPiF);
    for (size_t i = 0; i < points.size(); ++i) {
      Eigen::Vector3f q;
      if (!usable_offset(i, &q)) continue;
      const int slot = slot_of_id[rings[i]];
      const float az = Atan2(q.y(), q.x());
      by_ring[fill[slot]++] = {static_cast<int>(i), slot, az, internal::Elevation(q)};
      const int bin = static_cast<int>((az + kPiF) * bin_scale);
      ++azimuth_count[std::clamp(bin, 0, kAzimuthBins - 1)];
    }
  }
  const float seam = Seam(azimuth_count), turn = 2.0f * kPiF;
  float off_min = turn, off_max = 0.0f;
  for (size_t k = 0; k < usable; ++k) {
    RingPoint& u = by_ring[k];
    float off = u.offset - seam;
    if (off < 0.0f) off += turn;
    if (off >= turn) off -= turn;
    u.offset = off;
    off_min = std::min(off_min, off);
    off_max = std::max(off_max, off);
  }
  const double extent = static_cast<double>(off_max) - off_min;

  // Each ring in azimuth order; its median elevation, azimuth step and the columns its
  // windows of kDensityWindow steps need.
  std::vector<float> ring_step, window_need, values;
  std::vector<std::pair<double, int>> order;  // (median elevation, slot)
  size_t fullest = 0;
  for (int r = 0; r < ring_count; ++r) {
    RingPoint* const first = by_ring.get() + begin[r];
    RingPoint* const last = by_ring.get() + begin[r + 1];
    std::sort(first, last, [](const RingPoint& a, const RingPoint& b) {
      return a.offset < b.offset || (a.offset == b.offset && a.index < b.index);
    });
    fullest = std::max(fullest, begin[r + 1] - begin[r]);
    values.clear();
    for (auto it = first; it != last; ++it) values.push_back(it->elevation);
    order.emplace_back(Median(values), r);
    if (last - first >= 2) {
      values.clear();
      for (auto it = first + 1; it != last; ++it) values.push_back(it->offset - (it - 1)->offset);
      ring_step.push_back(static_cast<float>(Median(values)));
    }
    for (RingPoint* w = first; w + kDensityWindow < last; w += kDensityWindow) {
      const double span = static_cast<double>(w[kDensityWindow].offset) - w->offset;
      if (span > 0) window_need.push_back(static_cast<float>(kDensityWindow * extent / span + 1));
    }
  }
  std::stable_sort(order.begin(), order.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });

  const int rows = ring_count;
  int cols = params_.columns;
  if (cols == 0) {
    // One column per firing (the rings' median step), raised so that the rings' crowded
    // stretches fit too (the kDensityQuantile of their windows' needs, at most
    // kMaxDensityFactor times the step's), within ScanOrganizer's bound of a few cells
    // per point; then room for the fullest ring.
    const double step = Median(ring_step);
    const int64_t cap = std::max<int64_t>(4 * static_cast<int64_t>(usable), 1024) / rows;
    int64_t by_step = step > 0 ? ClampColumns(extent / step + 1) : 1;
    by_step = std::max<int64_t>(1, std::min<int64_t>(by_step, cap));
    int64_t by_density = 0;
    if (!window_need.empty()) {
      auto q = window_need.begin() +
               static_cast<std::ptrdiff_t>(kDensityQuantile * (window_need.size() - 1));
      std::nth_element(window_need.begin(), q, window_need.end());
      by_density = std::min<int64_t>({ClampColumns(*q), kMaxDensityFactor * by_step, cap});
    }
    const int64_t wanted = std::max<int64_t>({by_step, by_density, static_cast<int64_t>(fullest)});
    if (wanted * rows > ScanOrganizer::kMaxGridCells) {
      return Status::InvalidArgument("RingOrganizer: " + std::to_string(rows) + " rings x " +
                                     std::to_string(wanted) + " columns exceed " +
                                     std::to_string(ScanOrganizer::kMaxGridCells) + " cells");
    }
    cols = static_cast<int>(wanted);
  } else if (static_cast<int64_t>(cols) * rows > ScanOrganizer::kMaxGridCells) {
    return Status::InvalidArgument("RingOrganizer.columns: " + std::to_string(rows) + " rings x " +
                                   std::to_string(cols) + " columns exceed " +
                                   std::to_string(ScanOrganizer::kMaxGridCells) + " cells");
  }

  Scan s;
  s.width = cols;
  s.height = rows;
  const size_t cells = static_cast<size_t>(cols) * rows;
  s.points.assign(cells, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  s.valid.assign(cells, 0);
  const double col_scale = extent > 1e-9 ? (cols - 1) / extent : 0.0;
  std::vector<int> target, col;
  for (int row = 0; row < rows; ++row) {
    const int r = order[row].second;
    const RingPoint* ring = by_ring.get() + begin[r];
    const int n = static_cast<int>(begin[r + 1] - begin[r]);
    target.resize(n);
    for (int k = 0; k < n; ++k) {
      const double c = (static_cast<double>(ring[k].offset) - off_min) * col_scale + 0.5;
      target[k] = static_cast<int>(std::clamp(c, 0.0, static_cast<double>(cols - 1)));
    }
    if (n <= cols) {
      PlaceInOrder(target, cols, &col);
    } else {
      col = target;  // too few columns: crowded points share a cell
    }
    for (int k = 0; k < n; ++k) {
      const int cell = row * cols + col[k];
      const Eigen::Vector3f& p = points[ring[k].index];
      if (cell_of_point) (*cell_of_point)[ring[k].index] = cell;
      // Only with too few columns can a cell be taken: the nearer point occludes.
      if (!s.valid[cell] ||
          (p - viewpoint).squaredNorm() < (s.points[cell] - viewpoint).squaredNorm()) {
        s.points[cell] = p;
        s.valid[cell] = 1;
      }
    }
  }
  return s;
}

}  // namespace silhouette
