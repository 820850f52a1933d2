#include "silhouette/scan/organizer_analysis.h"

#include <cstring>
#include <limits>

#include "silhouette/core/simd.h"

namespace silhouette::internal {
namespace {

constexpr double kPi = std::numbers::pi;
// Successive points farther apart than this, and than kJumpFactor median steps, belong
// to different sweeps (3DTK example scans: 0.5 deg steps, 179.5 deg between lines).
constexpr double kMinSweepJumpRad = 5.0 * kPi / 180.0;
constexpr double kJumpFactor = 10.0;
// A list is in scan order when its median step between successive points is within
// this factor of the spacing of a uniformly filled grid over the same solid angle;
// shuffled lists have steps of the order of the whole extent.
constexpr double kOrderedFactor = 4.0;
// Lists up to this long find the widest empty sector by sorting, longer ones by bins.
constexpr size_t kSortedGapLimit = 4096;
constexpr int kGapBins = 4096;

// Atan2() over lanes.
SILHOUETTE_INLINE inline VecF Atan2Lanes(VecF y, VecF x) {
  const VecF ax = Select(x < 0.0f, -x, x), ay = Select(y < 0.0f, -y, y);
  const VecF hi = Select(ax > ay, ax, ay), lo = Select(ax > ay, ay, ax);
  VecF r = AtanUnit(Select(hi > 0.0f, lo / hi, VecF{}));
  r = Select(ay > ax, 0.5f * kPiF - r, r);
  r = Select(x < 0.0f, kPiF - r, r);
  return Select(y < 0.0f, -r, r);
}

// The squared chord between unit vectors an angle apart, and back (angles in [0, pi]).
inline double Chord2Of(double angle) {
  const double c = 2.0 * std::sin(0.5 * std::min(angle, kPi));
  return c * c;
}
inline double AngleOf(double chord2) {
  return 2.0 * std::asin(0.5 * std::sqrt(std::clamp(chord2, 0.0, 4.0)));
}

// The widest empty sector between cyclically successive azimuths: (the azimuth after it,
// its width). Exact for lists up to kSortedGapLimit points (sorted); longer lists are
// binned, and the sector is the widest between non-empty bins, from each bin's extremes:
// exact when that is wider than a bin (2 pi / kGapBins, 0.09 deg), since gaps inside a
// bin are narrower, and otherwise within a bin of it (the list then covers the circle).
std::pair<double, double> WidestGap(const std::vector<float>& az) {
  const size_t n = az.size();
  if (n <= kSortedGapLimit) {
    std::vector<float> sorted = az;
    std::sort(sorted.begin(), sorted.end());
    double widest = sorted.front() + kTwoPi - sorted.back();
    double start = sorted.front();
    for (size_t k = 1; k < n; ++k) {
      if (sorted[k] - sorted[k - 1] > widest) {
        widest = sorted[k] - sorted[k - 1];
        start = sorted[k];
      }
    }
    return {start, widest};
  }
  std::vector<float> lo(kGapBins, std::numeric_limits<float>::infinity());
  std::vector<float> hi(kGapBins, -std::numeric_limits<float>::infinity());
  const float scale = kGapBins / (2.0f * kPiF);
  for (float a : az) {
    const int b = std::clamp(static_cast<int>((a + kPiF) * scale), 0, kGapBins - 1);
    lo[b] = std::min(lo[b], a);
    hi[b] = std::max(hi[b], a);
  }
  int first = 0, last = kGapBins - 1;
  while (lo[first] > hi[first]) ++first;
  while (lo[last] > hi[last]) --last;
  double widest = lo[first] + kTwoPi - hi[last];
  double start = lo[first];
  for (int b = first + 1, prev = first; b <= last; ++b) {
    if (lo[b] > hi[b]) continue;
    if (lo[b] - hi[prev] > widest) {
      widest = lo[b] - hi[prev];
      start = lo[b];
    }
    prev = b;
  }
  return {start, widest};
}

// Fills a.usable, a.az, a.chord2 and a.daz (sized to the list) for the usable points
// (finite, non-zero: r^2 overflows to inf only past 1e19 m), kLanes points at a time;
// returns their count and the extremes of their elevations' sines z / |p|.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
size_t
MeasureList(const std::vector<Eigen::Vector3f>& points, ListAnalysis& a, float* sin_lo,
            float* sin_hi) {
  const size_t total = points.size();
  size_t n = 0;
  float lo = *sin_lo, hi = *sin_hi;
  // The last usable point's unit vector and azimuth, in lane kLanes - 1.
  VecF last_x{}, last_y{}, last_z{}, last_az{};
  auto one = [&](size_t i) SILHOUETTE_INLINE {
    const Eigen::Vector3f& p = points[i];
    const float r2 = p.squaredNorm();
    if (!(r2 > 0.0f && r2 < std::numeric_limits<float>::infinity())) return;
    const Eigen::Vector3f u = p * (1.0f / std::sqrt(r2));
    const float az = Atan2(p.y(), p.x());
    lo = std::min(lo, u.z());
    hi = std::max(hi, u.z());
    a.usable[n] = static_cast<int>(i);
    a.az[n] = az;
    a.chord2[n] = a.daz[n] = 0.0f;
    if (n > 0) {
      const Eigen::Vector3f last(last_x[kLanes - 1], last_y[kLanes - 1], last_z[kLanes - 1]);
      a.chord2[n] = (u - last).squaredNorm();
      float d = az - last_az[kLanes - 1];
      if (d > kPiF) d -= 2.0f * kPiF;
      if (d < -kPiF) d += 2.0f * kPiF;
      a.daz[n] = d;
    }
    last_x = Splat(u.x());
    last_y = Splat(u.y());
    last_z = Splat(u.z());
    last_az = Splat(az);
    ++n;
  };
  VecF vlo = Splat(lo), vhi = Splat(hi);
  const VecI lane = {0, 1, 2, 3, 4, 5, 6, 7};
  size_t i = 0;
  for (; i + kLanes <= total; i += kLanes) {
    VecF x, y, z;
    LoadPoints(&points[i], &x, &y, &z);
    const VecF r2 = x * x + y * y + z * z;
    const VecI usable = (r2 > 0.0f) & (r2 < std::numeric_limits<float>::infinity());
    if (n == 0 || Any(~usable)) {  // the first point, or some unusable: one at a time
      for (int l = 0; l < kLanes; ++l) one(i + l);
      continue;
    }
    const VecF inv = 1.0f / Sqrt(r2);
    const VecF ux = x * inv, uy = y * inv, uz = z * inv, az = Atan2Lanes(y, x);
    vlo = Select(uz < vlo, uz, vlo);
    vhi = Select(uz > vhi, uz, vhi);
    // Each lane's predecessor: the lane before, or the last point before the group.
    const VecF px = __builtin_shufflevector(last_x, ux, 7, 8, 9, 10, 11, 12, 13, 14);
    const VecF py = __builtin_shufflevector(last_y, uy, 7, 8, 9, 10, 11, 12, 13, 14);
    const VecF pz = __builtin_shufflevector(last_z, uz, 7, 8, 9, 10, 11, 12, 13, 14);
    const VecF paz = __builtin_shufflevector(last_az, az, 7, 8, 9, 10, 11, 12, 13, 14);
    const VecF dx = ux - px, dy = uy - py, dz = uz - pz;
    const VecF chord2 = dx * dx + dy * dy + dz * dz;
    VecF d = az - paz;
    d = Select(d > kPiF, d - 2.0f * kPiF, d);
    d = Select(d < -kPiF, d + 2.0f * kPiF, d);
    const VecI index = lane + static_cast<int32_t>(i);
    std::memcpy(&a.usable[n], &index, sizeof(index));
    std::memcpy(&a.az[n], &az, sizeof(az));
    std::memcpy(&a.chord2[n], &chord2, sizeof(chord2));
    std::memcpy(&a.daz[n], &d, sizeof(d));
    last_x = ux;
    last_y = uy;
    last_z = uz;
    last_az = az;
    n += kLanes;
  }
  for (; i < total; ++i) one(i);
  for (int l = 0; l < kLanes; ++l) {
    lo = std::min(lo, vlo[l]);
    hi = std::max(hi, vhi[l]);
  }
  *sin_lo = lo;
  *sin_hi = hi;
  return n;
}

}  // namespace

// Median of v (reordered); 0 when empty.
double Median(std::vector<float>& v) {
  if (v.empty()) return 0.0;
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

bool ListAnalysis::IsJump(size_t k) const {
  if (chord2[k] <= jump_chord2) return false;  // the threshold with none skipped
  const double skipped = static_cast<double>(usable[k] - usable[k - 1] - 1);
  return skipped == 0 || chord2[k] > Chord2Of(jump_rad + 2.0 * skipped * median_step);
}

ListAnalysis AnalyseList(const std::vector<Eigen::Vector3f>& points) {
  ListAnalysis a;
  a.points = &points;
  const size_t total = points.size();
  a.usable.resize(total);
  a.az.resize(total);
  a.chord2.resize(total);
  a.daz.resize(total);
  float sin_lo = 1.0f, sin_hi = -1.0f;  // elevation extremes through their sines
  const size_t n = MeasureList(points, a, &sin_lo, &sin_hi);
  for (auto* v : {&a.az, &a.chord2, &a.daz}) v->resize(n);
  a.usable.resize(n);
  if (n == 0) return a;

  // Azimuth extent: the complement of the widest empty sector, so a scan whose gap
  // lies behind the scanner (azimuths near +-pi) is not stretched over the circle.
  const auto [start, widest] = WidestGap(a.az);
  a.az_start = start;
  a.az_extent = std::max(0.0, kTwoPi - widest);
  a.el_min = std::asin(std::clamp(static_cast<double>(sin_lo), -1.0, 1.0));
  a.el_max = std::asin(std::clamp(static_cast<double>(sin_hi), -1.0, 1.0));

  Sampler step_sampler(n);
  std::vector<float> chords2;
  chords2.reserve(step_sampler.Expected(n));
  for (size_t k = 1; k < n; k += step_sampler.Gap()) {
    if (a.chord2[k] > 1e-18f) chords2.push_back(a.chord2[k]);
  }
  a.median_step = AngleOf(Median(chords2));  // the angle is monotone in the chord
  a.jump_rad = std::max(kMinSweepJumpRad, kJumpFactor * a.median_step);
  a.jump_chord2 = Chord2Of(a.jump_rad);
  // Steps within sweeps, and azimuth advances (between vertical sweeps).
  const float jump = static_cast<float>(a.jump_chord2);
  const float moves = static_cast<float>(0.25 * a.median_step);
  std::vector<float> daz_abs, daz_across, del_abs, advances;
  Sampler sampler(n);
  daz_abs.reserve(sampler.Expected(n));
  daz_across.reserve(sampler.Expected(n));
  del_abs.reserve(sampler.Expected(n));
  for (size_t k = 1; k < n; k += sampler.Gap()) {
    if (!(a.chord2[k] > 1e-18f && a.chord2[k] <= jump)) continue;
    const float d = std::abs(a.daz[k]);
    const float el0 = Elevation(a.Point(k - 1)), el1 = Elevation(a.Point(k));
    daz_abs.push_back(d);
    daz_across.push_back(d * std::cos(0.5f * (el0 + el1)));
    del_abs.push_back(std::abs(el1 - el0));
  }
  // Advances are few in a list of vertical sweeps (one per sweep): sampled among
  // themselves.
  size_t moving = 0;
  for (size_t k = 1; k < n; ++k) moving += std::abs(a.daz[k]) > moves;
  Sampler advance_sampler(moving);
  advances.reserve(advance_sampler.Expected(moving));
  for (size_t k = 1, next = 0, seen = 0; k < n; ++k) {
    const float d = std::abs(a.daz[k]);
    if (!(d > moves)) continue;
    if (seen++ == next) {
      advances.push_back(d);
      next += advance_sampler.Gap();
    }
  }
  a.median_abs_daz = Median(daz_abs);
  if (advances.size() >= 2) a.median_sweep_advance = Median(advances);
  a.median_abs_del = Median(del_abs);
  a.horizontal = Median(daz_across) >= a.median_abs_del;

  const double solid_angle = a.az_extent * (std::sin(a.el_max) - std::sin(a.el_min));
  const double uniform_spacing = std::sqrt(std::max(solid_angle, 0.0) / static_cast<double>(n));
  a.ordered = n >= 3 && a.median_step > 0 && a.median_step <= kOrderedFactor * uniform_spacing;
  return a;
}

}  // namespace silhouette::internal
