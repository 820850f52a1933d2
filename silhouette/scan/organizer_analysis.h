// Internal to silhouette_scan: what ScanOrganizer (organizer.cc) measures of a point
// list before choosing a grid, and the float helpers it shares with it. Not part of the
// library's contract.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#pragma GCC diagnostic ignored "-Wpsabi"

namespace silhouette::internal {

inline constexpr double kTwoPi = 2.0 * std::numbers::pi;
inline constexpr float kPiF = std::numbers::pi_v<float>;
// Medians over more values than this are taken over about this many of them (Sampler):
// the sizes they set move by a fraction of a cell, and full selections over a 120k-point
// lidar scan would cost more than the rest of the organisation.
inline constexpr size_t kMedianSamples = 2048;

// atan(t) for t in [0, 1] to 1.4e-7 rad in float: an odd degree-15 polynomial, fitted
// for least maximum error. T is float or a lane vector; always inlined, as it runs in
// target_clones clones too (its ABI is then irrelevant: hence the pragma above, for the
// two files that include this header).
template <typename T>
__attribute__((always_inline)) inline T AtanUnit(const T& t) {
  const T s = t * t;
  T r = s * -4.054567009e-03f + 2.186295758e-02f;
  r = r * s - 5.591232720e-02f;
  r = r * s + 9.642197449e-02f;
  r = r * s - 1.390862965e-01f;
  r = r * s + 1.994656569e-01f;
  r = r * s - 3.332986079e-01f;
  r = r * s + 9.999993356e-01f;
  return r * t;
}

// atan2 to 2e-7 rad, an order of magnitude cheaper than std::atan2 in double (cells are
// a thousand times wider than its error); atan2(+-0, 0) = 0.
inline float Atan2(float y, float x) {
  const float ax = std::abs(x), ay = std::abs(y), hi = std::max(ax, ay);
  float r = AtanUnit(hi > 0.0f ? std::min(ax, ay) / hi : 0.0f);
  if (ay > ax) r = 0.5f * kPiF - r;
  if (x < 0.0f) r = kPiF - r;
  return y < 0.0f ? -r : r;
}
inline float Elevation(const Eigen::Vector3f& p) {
  return Atan2(p.z(), std::sqrt(p.x() * p.x() + p.y() * p.y()));
}

// Per point arrays of a block of the list, at most kBlock long: on the stack, and Eigen
// evaluates their expressions a SIMD packet at a time.
inline constexpr int kBlock = 256;
using BlockF = Eigen::Array<float, Eigen::Dynamic, 1, 0, kBlock, 1>;

// Median of v (reordered); 0 when empty.
double Median(std::vector<float>& v);

// Indices of a sample for a median from `count` values: all of them when there are at
// most `target`, else about `target` at random gaps, uniform in [1, 2g - 1] for a mean
// gap g, from a fixed LCG (runs repeat). Random gaps rather than every g-th value,
// which would alias periodic lists: a lidar's firing order, a return missing every few
// points.
class Sampler {
 public:
  explicit Sampler(size_t count, size_t target = kMedianSamples)
      : mean_gap_(std::max<size_t>(1, count / target)) {}
  size_t Gap() {
    if (mean_gap_ == 1) return 1;
    state_ = state_ * 6364136223846793005ull + 1442695040888963407ull;
    return 1 + (state_ >> 33) % (2 * mean_gap_ - 1);
  }
  size_t Expected(size_t count) const { return count / mean_gap_ + 1; }

 private:
  size_t mean_gap_;
  uint64_t state_ = 2006;
};

// What the organizer needs to know about a point list, computed once. Per usable point
// in float, structure of arrays; elevations are computed where needed (Elevation()).
struct ListAnalysis {
  const std::vector<Eigen::Vector3f>* points = nullptr;
  std::vector<int> usable;  // list indices of finite, non-zero points, in order
  std::vector<float> az;    // azimuth atan2(y, x)
  // chord2[k]: |u_k - u_{k-1}|^2 of the unit vectors of usable k-1 and k (chord2[0] =
  // 0), a monotone stand-in for the angle between them, 2 asin(|.| / 2), free of atan2
  // and square roots.
  std::vector<float> chord2;
  std::vector<float> daz;  // signed azimuth change, wrapped to [-pi, pi]
  double az_start = 0;     // azimuth just after the widest empty sector
  double az_extent = 0;    // every azimuth lies in [az_start, az_start + az_extent]
  double el_min = 0, el_max = 0;
  double median_step = 0;     // the angle between successive points
  double median_abs_daz = 0;  // over steps below the sweep jump
  double median_abs_del = 0;
  // Vertical sweeps: median azimuth advance where the azimuth moves at all (between
  // sweeps); 0 when fewer than two such steps.
  double median_sweep_advance = 0;
  double jump_rad = 0;     // sweep separation threshold between neighbours in the list
  double jump_chord2 = 0;  // Chord2Of(jump_rad)

  const Eigen::Vector3f& Point(size_t k) const { return (*points)[usable[k]]; }
  // A jump separates sweeps when the step exceeds jump_rad plus what the unusable
  // points skipped between the two could account for (missing returns, 2x margin).
  bool IsJump(size_t k) const;
  bool ordered = false;
  bool horizontal = true;  // successive points move more across than up or down

  // Azimuth measured from az_start, in [0, 2 pi).
  double AzOffset(double a) const {
    double d = a - az_start;
    if (d < 0) d += kTwoPi;
    if (d >= kTwoPi) d -= kTwoPi;
    return d;
  }
};

// Measures `points` (kept by pointer in the result: it must outlive it).
ListAnalysis AnalyseList(const std::vector<Eigen::Vector3f>& points);

}  // namespace silhouette::internal
