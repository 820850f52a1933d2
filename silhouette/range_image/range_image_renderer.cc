#include "silhouette/range_image/range_image_renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "silhouette/range_image/sensor_resolution.h"

namespace silhouette {
namespace internal {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Empty pixels framing the rendered extent, so an object at the edge of the scan still
// gets a closed black border (findContours also ignores the image's outermost ring).
constexpr int kMarginPx = 2;
// Azimuth occupancy histogram used to find where the scan has no data (the image seam).
constexpr int kAzimuthBins = 720;  // 0.5 deg
// A scan whose largest empty azimuth sector is narrower than this is a full turn: the
// image then spans 360 deg with its seam straight behind the view.
constexpr double kFullTurnMaxGapRad = 5.0 * kPi / 180.0;
// Inside test tolerance of the edge functions (px^2). Pixel centres on an edge shared by
// two triangles are then drawn by both instead of, by rounding, by neither.
constexpr float kEdgeEps = 1e-5f;
// Triangles smaller than this (px^2) cover no pixel centre reliably; skipped.
constexpr float kMinAreaPx2 = 1e-6f;

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

double WrapTwoPi(double a) {
  a = std::fmod(a, kTwoPi);
  return a < 0 ? a + kTwoPi : a;
}

// Structure-of-arrays of the scan points as seen from the view, one entry per scan cell.
// The arrays live in per-thread scratch reused across calls: a 361 x 500 scan needs
// ~3 MB of them, and fresh pages cost more to fault in than the projection itself.
struct Vertices {
  float* a = nullptr;      // azimuth [0, 2pi), then pixel x
  float* b = nullptr;      // elevation (-pi/2, pi/2], then pixel y
  float* range = nullptr;  // from the view origin (gray value, z-buffer); NaN: not drawable
  // From the scanner (the jump test: the mesh is the scan's own in every view); NaN
  // where not drawable, so every comparison with it fails. May alias `range`.
  float* jump_range = nullptr;
  uint8_t* drawable = nullptr;
  uint8_t* used = nullptr;  // part of a drawn triangle
  int n = 0;
  int num_drawable = 0;
  int num_removed = 0;
  int num_out_of_range = 0;
};

struct Scratch {
  std::vector<float> a, b, range, jump_range;
  std::vector<uint8_t> drawable, used;
};

Vertices ThreadVertices(int n, bool need_jump_range) {
  thread_local Scratch s;  // Render() is const and thread-safe: one scratch per thread
  s.a.resize(n);
  s.b.resize(n);
  s.range.resize(n);
  s.drawable.resize(n);
  s.used.assign(n, 0);
  if (need_jump_range) s.jump_range.resize(n);
  Vertices v;
  v.a = s.a.data();
  v.b = s.b.data();
  v.range = s.range.data();
  v.jump_range = need_jump_range ? s.jump_range.data() : v.range;
  v.drawable = s.drawable.data();
  v.used = s.used.data();
  v.n = n;
  return v;
}

Status ProjectVertices(const Scan& scan, const LabelGrid& labels,
                       const Eigen::Isometry3d& view_from_scanner,
                       const RangeImageRenderer::Params& params, Vertices* v) {
  const int n = scan.size();
  const bool identity = view_from_scanner.matrix() == Eigen::Matrix4d::Identity();
  *v = ThreadVertices(n, !identity);
  float* jump = identity ? nullptr : v->jump_range;
  const Eigen::Matrix3f rot = view_from_scanner.linear().cast<float>();
  const Eigen::Vector3f trans = view_from_scanner.translation().cast<float>();
  const bool have_labels = !labels.empty();
  const float min_r = static_cast<float>(params.min_range_m);
  const float max_r = static_cast<float>(params.max_range_m);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Blocks small enough for L1, so OpenCV's vectorised polar conversion (angle error
  // < 0.01 deg, 1/25 px at 4 px/deg) runs on data just written.
  constexpr int kBlock = 1024;
  float xs[kBlock], ys[kBlock], zs[kBlock], rho[kBlock];
  for (int start = 0; start < n; start += kBlock) {
    const int len = std::min(kBlock, n - start);
    for (int k = 0; k < len; ++k) {
      const int i = start + k;
      const Eigen::Vector3f& p = scan.points[i];
      bool ok = scan.valid[i] != 0;
      if (ok && !p.allFinite()) {
        return Status::InvalidArgument("scan.points[" + std::to_string(i) +
                                       "]: marked valid but not finite");
      }
      if (ok && have_labels && params.Removes(labels[i])) {
        ok = false;
        ++v->num_removed;
      }
      v->drawable[i] = ok;
      // Non-drawable cells get a harmless direction so no NaN enters the conversion.
      Eigen::Vector3f q(1, 0, 0);
      if (ok) q = identity ? p : Eigen::Vector3f(rot * p + trans);
      xs[k] = q.x();
      ys[k] = q.y();
      zs[k] = q.z();
      if (jump) jump[i] = ok ? p.norm() : nan;
    }
    cv::Mat1f x(1, len, xs), y(1, len, ys), z(1, len, zs), r(1, len, rho);
    cv::Mat1f az(1, len, v->a + start), el(1, len, v->b + start), range(1, len, v->range + start);
    cv::cartToPolar(x, y, r, az);
    cv::cartToPolar(r, z, range, el);
    for (int k = 0; k < len; ++k) {
      const int i = start + k;
      float& e = v->b[i];
      if (e > static_cast<float>(kPi)) e -= static_cast<float>(kTwoPi);  // (-pi/2, pi/2]
      const float rv = v->range[i];
      if (!v->drawable[i]) {
        v->range[i] = nan;
      } else if (!(rv > 0.f) || rv < min_r || rv > max_r) {
        v->drawable[i] = 0;
        v->range[i] = nan;
        if (jump) jump[i] = nan;
        ++v->num_out_of_range;
      } else {
        ++v->num_drawable;
      }
    }
  }
  return Status::Ok();
}

// Fits the image window to the angular extent of the drawable points.
SphericalProjection FitProjection(const Vertices& v, const RangeImageRenderer::Params& params,
                                  double pixels_per_degree) {
  const int n = v.n;
  const double rad_per_px = kPi / 180.0 / pixels_per_degree;
  SphericalProjection proj;
  proj.rad_per_px = rad_per_px;

  // Azimuth: the seam goes into the largest sector without data. One pass fills an
  // occupancy histogram that keeps each bin's extreme azimuths, so the exact extent
  // follows from the bins on either side of the gap.
  std::array<float, kAzimuthBins> bin_lo, bin_hi;
  bin_lo.fill(std::numeric_limits<float>::max());
  bin_hi.fill(-std::numeric_limits<float>::max());
  float el_lo = std::numeric_limits<float>::max(), el_hi = -el_lo;
  const float bins_per_rad = static_cast<float>(kAzimuthBins / kTwoPi);
  for (int i = 0; i < n; ++i) {
    if (!v.drawable[i]) continue;
    const float az = v.a[i];
    const int bin = std::min(kAzimuthBins - 1, static_cast<int>(az * bins_per_rad));
    bin_lo[bin] = std::min(bin_lo[bin], az);
    bin_hi[bin] = std::max(bin_hi[bin], az);
    el_lo = std::min(el_lo, v.b[i]);
    el_hi = std::max(el_hi, v.b[i]);
  }
  const auto occupied = [&](int bin) { return bin_lo[bin] <= bin_hi[bin]; };
  int best_start = 0, best_len = 0;
  for (int start = 0; start < kAzimuthBins; ++start) {
    if (occupied(start) || !occupied((start + kAzimuthBins - 1) % kAzimuthBins)) continue;
    int len = 0;
    while (len < kAzimuthBins && !occupied((start + len) % kAzimuthBins)) ++len;
    if (len > best_len) best_len = len, best_start = start;
  }
  const double bin_rad = kTwoPi / kAzimuthBins;
  const bool full_turn = best_len * bin_rad < kFullTurnMaxGapRad;
  double seam, lo, hi;  // content spans [lo, hi] in azimuth relative to the seam
  if (full_turn) {
    seam = kPi;  // behind the view: forward is the image centre
    lo = 0;
    hi = kTwoPi;
  } else {
    seam = (best_start + 0.5 * best_len) * bin_rad;
    const int first = (best_start + best_len) % kAzimuthBins;         // after the gap
    const int last = (best_start + kAzimuthBins - 1) % kAzimuthBins;  // before it
    lo = WrapTwoPi(bin_lo[first] - seam);
    hi = WrapTwoPi(bin_hi[last] - seam);
  }
  const double width_cap_rad = (params.max_width_px - 2 * kMarginPx - 1) * rad_per_px;
  const double fov_h =
      std::min({hi - lo, params.max_fov_horizontal_deg * kPi / 180.0, width_cap_rad});
  if (full_turn && fov_h >= kTwoPi - 1e-9) {
    // A whole turn: no margin, the rasteriser wraps triangles across the two edges.
    proj.width = static_cast<int>(std::ceil(kTwoPi / rad_per_px - 1e-6));
    proj.azimuth_max_rad = kPi;
  } else {
    // Capped: keep the part nearest the view's forward axis.
    const double forward = WrapTwoPi(-seam);
    const double centre = std::clamp(forward, lo + 0.5 * fov_h, hi - 0.5 * fov_h);
    // Half a pixel more on each side puts the extreme points on pixel centres.
    proj.width = static_cast<int>(std::ceil(fov_h / rad_per_px + 1.0)) + 2 * kMarginPx;
    double az_max = seam + centre + 0.5 * fov_h + (kMarginPx + 0.5) * rad_per_px;
    az_max = WrapTwoPi(az_max + kPi) - kPi;  // [-pi, pi)
    proj.azimuth_max_rad = az_max;
  }

  const double height_cap_rad = (params.max_height_px - 2 * kMarginPx - 1) * rad_per_px;
  const double fov_v = std::min({static_cast<double>(el_hi - el_lo),
                                 params.max_fov_vertical_deg * kPi / 180.0, height_cap_rad});
  const double el_centre = std::clamp(0.0, el_lo + 0.5 * fov_v, el_hi - 0.5 * fov_v);
  proj.height = static_cast<int>(std::ceil(fov_v / rad_per_px + 1.0)) + 2 * kMarginPx;
  proj.elevation_max_rad = el_centre + 0.5 * fov_v + (kMarginPx + 0.5) * rad_per_px;
  return proj;
}

// Turns azimuth/elevation into pixel coordinates in place (same formula as
// SphericalProjection::Project).
void ToPixels(const SphericalProjection& proj, Vertices* v) {
  const int n = v->n;
  const float inv = static_cast<float>(1.0 / proj.rad_per_px);
  const float turn = static_cast<float>(kTwoPi / proj.rad_per_px);
  const float low = 0.5f * proj.width - 0.5f * turn;
  const float high = low + turn;
  const float az_max = static_cast<float>(proj.azimuth_max_rad);
  const float el_max = static_cast<float>(proj.elevation_max_rad);
  float* a = v->a;
  float* b = v->b;
  for (int i = 0; i < n; ++i) {
    float x = (az_max - a[i]) * inv;
    x += x < low ? turn : 0.f;
    x += x < low ? turn : 0.f;
    x -= x >= high ? turn : 0.f;
    a[i] = x;
    b[i] = (el_max - b[i]) * inv;
  }
}

// The mesh's jump rule: two vertices are one surface when their ranges from the scanner
// differ by at most max_jump_m + max_jump_fraction x the nearer (false when either is
// not drawable: NaN compares false).
struct JumpRule {
  explicit JumpRule(const RangeImageRenderer::Params& params)
      : jump_m(static_cast<float>(params.max_jump_m)),
        jump_frac(static_cast<float>(params.max_jump_fraction)) {}
  bool Joins(float ri, float rj) const {
    return std::fabs(ri - rj) <= jump_m + jump_frac * std::min(ri, rj);
  }
  float jump_m, jump_frac;
};

// Moves each flying pixel onto the nearer surface beside it: a drawable cell whose
// scanner range lies between those of its two row neighbours, or of its two column
// neighbours, and which the jump rule joins to neither (the neighbours drawable), unless
// it is joined to both of its neighbours the other way (a thin object). Decided
// on the ranges as projected (a snapped cell decides none of its neighbours); the cell
// keeps its direction from the scanner and takes the nearer neighbour's range, and its
// vertex is projected again for the view. REQUIRES: ProjectVertices ran, before ToPixels.
void SnapFlyingPixels(const Scan& scan, const RangeImageRenderer::Params& params,
                      const Eigen::Isometry3d& view_from_scanner, Vertices* v) {
  const int w = scan.width, h = scan.height;
  const JumpRule jump(params);
  const float* jr = v->jump_range;
  const uint8_t* ok = v->drawable;
  struct Snap {
    int cell;
    float range;
  };
  thread_local std::vector<Snap> snaps;
  snaps.clear();
  constexpr float kNone = std::numeric_limits<float>::infinity();
  // The nearer range of the pair (x, y) when cell i flies between them, else kNone.
  const auto between = [&](int i, int x, int y) {
    if (!ok[x] || !ok[y]) return kNone;
    const float near = std::min(jr[x], jr[y]), far = std::max(jr[x], jr[y]);
    const float r = jr[i];
    if (!(near < r && r < far) || jump.Joins(r, near) || jump.Joins(r, far)) return kNone;
    return near;
  };
  const auto joined = [&](int i, int x) { return ok[x] && jump.Joins(jr[i], jr[x]); };
  for (int row = 1; row + 1 < h; ++row) {
    for (int col = 1; col + 1 < w; ++col) {
      const int i = row * w + col;
      if (!ok[i]) continue;
      // A thin object (a pole, a chair leg one cell wide) lies between its neighbours
      // across it but continues along it: joined to both of those, it stays.
      const bool along_column = joined(i, i - w) && joined(i, i + w);
      const bool along_row = joined(i, i - 1) && joined(i, i + 1);
      const float target = std::min(along_column ? kNone : between(i, i - 1, i + 1),
                                    along_row ? kNone : between(i, i - w, i + w));
      if (target < kNone) snaps.push_back({i, target});
    }
  }
  if (snaps.empty()) return;
  const bool identity = v->jump_range == v->range;
  const Eigen::Matrix3f rot = view_from_scanner.linear().cast<float>();
  const Eigen::Vector3f trans = view_from_scanner.translation().cast<float>();
  const float min_r = static_cast<float>(params.min_range_m);
  const float max_r = static_cast<float>(params.max_range_m);
  for (const Snap& sn : snaps) {
    if (identity) {
      v->range[sn.cell] = sn.range;  // same direction, nearer
      continue;
    }
    const Eigen::Vector3f& p = scan.points[sn.cell];
    const Eigen::Vector3f q = rot * (p * (sn.range / p.norm())) + trans;
    const float range = q.norm();
    if (!(range >= min_r && range <= max_r)) continue;
    float az = std::atan2(q.y(), q.x());
    if (az < 0.f) az += static_cast<float>(kTwoPi);
    v->a[sn.cell] = az;
    v->b[sn.cell] = std::atan2(q.z(), std::hypot(q.x(), q.y()));
    v->range[sn.cell] = range;
    v->jump_range[sn.cell] = sn.range;
  }
}

// Gives each cell without a return that lies in a run of at most max_dropout_cells such
// cells, along its row or else its column, between two drawable cells joined by the
// jump rule, a vertex interpolated between them (pixel position and ranges), so that
// the mesh closes over it as over any other cell. A run ended by a cell that has a
// return but is not drawable (a removed floor point, one out of range) is not a
// dropout. Decided on the scan's own cells only (a filled cell bridges nothing); rows
// first, then columns for the cells the rows left. Returns, per cell, the real cell a
// filled one stands for in the point index (the nearer end of its run), or an empty
// vector when no cell was filled. REQUIRES: ToPixels ran.
std::vector<int> FillDropouts(const Scan& scan, const RangeImageRenderer::Params& params,
                              const SphericalProjection& proj, Vertices* v) {
  const int w = scan.width, h = scan.height, reach = params.max_dropout_cells;
  const uint8_t* valid = scan.valid.data();
  const float half_turn = static_cast<float>(kPi / proj.rad_per_px);
  const JumpRule jump(params);
  struct Fill {
    int cell, from, to;
    float t;
  };
  thread_local std::vector<Fill> fills;
  thread_local std::vector<uint8_t> filled;
  fills.clear();
  // The run of cells first, first + stride, ... (count of them) between the cells a
  // and b: filled when a and b are one surface.
  const auto bridge = [&](int a, int b, int first, int stride, int count) {
    if (!v->drawable[a] || !v->drawable[b] || !jump.Joins(v->jump_range[a], v->jump_range[b]))
      return;
    if (std::fabs(v->a[a] - v->a[b]) > half_turn) return;  // across the image seam
    if (filled.empty()) filled.assign(static_cast<size_t>(v->n), 0);
    for (int k = 0; k < count; ++k) {
      const int cell = first + k * stride;
      if (filled[cell]) continue;
      filled[cell] = 1;
      fills.push_back({cell, a, b, static_cast<float>(k + 1) / static_cast<float>(count + 1)});
    }
  };
  filled.clear();
  for (int r = 0; r < h; ++r) {
    const uint8_t* row = valid + static_cast<ptrdiff_t>(r) * w;
    for (int c = 0; c < w;) {
      if (row[c]) {
        ++c;
        continue;
      }
      const int start = c;
      while (c < w && !row[c]) ++c;
      if (start > 0 && c < w && c - start <= reach) {
        bridge(r * w + start - 1, r * w + c, r * w + start, 1, c - start);
      }
    }
  }
  thread_local std::vector<int> run_start;  // per column, the first row of its open run
  run_start.assign(static_cast<size_t>(w), -1);
  for (int r = 0; r < h; ++r) {
    const uint8_t* row = valid + static_cast<ptrdiff_t>(r) * w;
    for (int c = 0; c < w; ++c) {
      if (!row[c]) {
        if (run_start[c] < 0) run_start[c] = r;
        continue;
      }
      const int start = run_start[c];
      run_start[c] = -1;
      if (start > 0 && r - start <= reach) {
        bridge((start - 1) * w + c, r * w + c, start * w + c, w, r - start);
      }
    }
  }
  if (fills.empty()) return {};
  std::vector<int> stand_in(v->n);
  for (int i = 0; i < v->n; ++i) stand_in[i] = i;
  const bool separate_jump = v->jump_range != v->range;
  for (const Fill& f : fills) {
    const auto lerp = [&](const float* x) { return x[f.from] + f.t * (x[f.to] - x[f.from]); };
    v->a[f.cell] = lerp(v->a);
    v->b[f.cell] = lerp(v->b);
    v->range[f.cell] = lerp(v->range);
    if (separate_jump) v->jump_range[f.cell] = lerp(v->jump_range);
    v->drawable[f.cell] = 1;
    stand_in[f.cell] = f.t <= 0.5f ? f.from : f.to;
  }
  return stand_in;
}

// Replaces the filled cells in a rendered point index by the real cells they stand for.
void PointToStandIns(const std::vector<int>& stand_in, cv::Mat1i* point_index) {
  for (int r = 0; r < point_index->rows; ++r) {
    int* idx = (*point_index)[r];
    for (int c = 0; c < point_index->cols; ++c) {
      if (idx[c] >= 0) idx[c] = stand_in[idx[c]];
    }
  }
}

// floor() / ceil() of the finite, moderate pixel coordinates here (|x| < 2^31) by integer
// conversion: the baseline x86-64 build has no SSE4.1 rounding instruction.
inline int FloorInt(float x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<float>(i));
}
inline int CeilInt(float x) {
  const int i = static_cast<int>(x);
  return i + (x > static_cast<float>(i));
}

// Draws the scan grid as triangles into a z-buffer (nearest range wins).
class MeshRasteriser {
 public:
  MeshRasteriser(const Vertices& v, const SphericalProjection& proj,
                 const RangeImageRenderer::Params& params, float* zbuf, int* index)
      : x_(v.a),
        y_(v.b),
        r_(v.range),
        jr_(v.jump_range),
        d_(v.drawable),
        used_(v.used),
        n_(v.n),
        w_(proj.width),
        h_(proj.height),
        turn_(static_cast<float>(kTwoPi / proj.rad_per_px)),
        centre_(0.5f * proj.width),
        jump_(params),
        zbuf_(zbuf),
        index_(index) {}

  // Each grid cell (r,c),(r,c+1),(r+1,c),(r+1,c+1) becomes two triangles along the
  // diagonal that keeps more of them, or, both kept, the one with the smaller range
  // difference (it follows the surface). A triangle is kept when its three vertices are
  // drawable and none of its edges spans a range jump.
  void DrawGrid(int grid_w, int grid_h) {
    for (int r = 0; r + 1 < grid_h; ++r) {
      const uint8_t* d0 = d_ + static_cast<ptrdiff_t>(r) * grid_w;
      const uint8_t* d1 = d0 + grid_w;
      for (int c = 0; c + 1 < grid_w; ++c) {
        if (d0[c] + d0[c + 1] + d1[c] + d1[c + 1] < 3) continue;
        const int a = r * grid_w + c, b = a + 1, cc = a + grid_w, dd = cc + 1;
        const bool ab = Edge(a, b), cd = Edge(cc, dd), ac = Edge(a, cc), bd = Edge(b, dd);
        const bool ad = Edge(a, dd), bc = Edge(b, cc);
        const bool t1 = ab && ac && bc, t2 = bd && cd && bc;  // diagonal b-c
        const bool t3 = ab && bd && ad, t4 = ad && cd && ac;  // diagonal a-d
        const int n_bc = t1 + t2, n_ad = t3 + t4;
        if (n_bc == 0 && n_ad == 0) continue;
        const bool use_bc = n_bc > n_ad || (n_bc == n_ad && std::fabs(jr_[b] - jr_[cc]) <=
                                                                std::fabs(jr_[a] - jr_[dd]));
        if (use_bc) {
          if (t1) Triangle(a, b, cc);
          if (t2) Triangle(b, dd, cc);
        } else {
          if (t3) Triangle(a, b, dd);
          if (t4) Triangle(a, dd, cc);
        }
      }
    }
  }

  // Points that are part of no triangle (isolated returns, one-point-wide structures)
  // still show as one pixel each, so thin objects are not lost entirely.
  void SplatLoosePoints() {
    for (int i = 0; i < n_; ++i) {
      if (!d_[i] || used_[i]) continue;
      const float x = x_[i], y = y_[i];
      if (!(x >= 0 && x < w_ && y >= 0 && y < h_)) continue;
      const int p = static_cast<int>(y) * w_ + static_cast<int>(x);
      if (r_[i] < zbuf_[p]) {
        zbuf_[p] = r_[i];
        index_[p] = i;
      }
    }
  }

 private:
  // False when either end is not drawable (NaN range) or the ranges jump.
  bool Edge(int i, int j) const { return jump_.Joins(jr_[i], jr_[j]); }

  void Triangle(int i0, int i1, int i2) {
    used_[i0] = used_[i1] = used_[i2] = 1;
    float x0 = x_[i0], x1 = x_[i1], x2 = x_[i2];
    const float span = std::max({x0, x1, x2}) - std::min({x0, x1, x2});
    if (span > 0.5f * turn_) {
      // The triangle straddles the azimuth wrap opposite the image centre (e.g. the
      // +-pi seam of a 360 deg image): move its left vertices a turn right, so it is
      // contiguous, and draw it at both ends; clipping keeps what is inside.
      x0 += x0 < centre_ ? turn_ : 0.f;
      x1 += x1 < centre_ ? turn_ : 0.f;
      x2 += x2 < centre_ ? turn_ : 0.f;
      Fill(x0, x1, x2, i0, i1, i2);
      Fill(x0 - turn_, x1 - turn_, x2 - turn_, i0, i1, i2);
      return;
    }
    Fill(x0, x1, x2, i0, i1, i2);
  }

  // Scan-converts one triangle: pixel centres inside get the barycentric range; the
  // pixel keeps the vertex with the largest weight as its point.
  void Fill(float x0, float x1, float x2, int i0, int i1, int i2) {
    float y0 = y_[i0], y1 = y_[i1], y2 = y_[i2];
    // Pixel centres (px + 0.5, py + 0.5) inside the bounding box, clipped to the image.
    const int px0 = std::max(0, CeilInt(std::min({x0, x1, x2}) - 0.5f));
    const int px1 = std::min(w_ - 1, FloorInt(std::max({x0, x1, x2}) - 0.5f));
    if (px0 > px1) return;
    const int py0 = std::max(0, CeilInt(std::min({y0, y1, y2}) - 0.5f));
    const int py1 = std::min(h_ - 1, FloorInt(std::max({y0, y1, y2}) - 0.5f));
    if (py0 > py1) return;
    float area = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0);
    if (area < 0) {
      std::swap(x1, x2);
      std::swap(y1, y2);
      std::swap(i1, i2);
      area = -area;
    }
    if (!(area > kMinAreaPx2)) return;
    // Edge functions at the first pixel centre, taken relative to a vertex (small
    // numbers, so no cancellation), then stepped: w_k is twice the area of the
    // sub-triangle opposite vertex k.
    const float sx = px0 + 0.5f, sy = py0 + 0.5f;
    float w0_row = (x2 - x1) * (sy - y1) - (y2 - y1) * (sx - x1);
    float w1_row = (x0 - x2) * (sy - y2) - (y0 - y2) * (sx - x2);
    float w2_row = (x1 - x0) * (sy - y0) - (y1 - y0) * (sx - x0);
    const float dx0 = y1 - y2, dx1 = y2 - y0, dx2 = y0 - y1;
    const float dy0 = x2 - x1, dy1 = x0 - x2, dy2 = x1 - x0;
    const float inv_area = 1.f / area;
    const float r0 = r_[i0] * inv_area, r1 = r_[i1] * inv_area, r2 = r_[i2] * inv_area;
    for (int py = py0; py <= py1; ++py) {
      float w0 = w0_row, w1 = w1_row, w2 = w2_row;
      float* z = zbuf_ + static_cast<ptrdiff_t>(py) * w_;
      int* idx = index_ + static_cast<ptrdiff_t>(py) * w_;
      for (int px = px0; px <= px1; ++px) {
        // Branch-free: inside/outside is a coin toss for these tiny triangles.
        const float r = w0 * r0 + w1 * r1 + w2 * r2;
        const bool take = (std::min({w0, w1, w2}) >= -kEdgeEps) & (r < z[px]);
        const int nearest = w0 >= w1 ? (w0 >= w2 ? i0 : i2) : (w1 >= w2 ? i1 : i2);
        z[px] = take ? r : z[px];
        idx[px] = take ? nearest : idx[px];
        w0 += dx0;
        w1 += dx1;
        w2 += dx2;
      }
      w0_row += dy0;
      w1_row += dy1;
      w2_row += dy2;
    }
  }

  const float* x_;
  const float* y_;
  const float* r_;
  const float* jr_;
  const uint8_t* d_;
  uint8_t* used_;
  int n_;
  int w_, h_;
  float turn_, centre_;
  JumpRule jump_;
  float* zbuf_;
  int* index_;
};

}  // namespace
}  // namespace internal

Status RangeImageRenderer::Params::Validate() const {
  using internal::Num;
  if (!(std::isfinite(pixels_per_degree) && pixels_per_degree > 0)) {
    return Status::InvalidArgument("pixels_per_degree: must be finite and > 0, got " +
                                   Num(pixels_per_degree));
  }
  if (!(std::isfinite(sensor_oversampling) && sensor_oversampling > 0)) {
    return Status::InvalidArgument("sensor_oversampling: must be finite and > 0, got " +
                                   Num(sensor_oversampling));
  }
  if (!(std::isfinite(max_pixels_per_degree) && max_pixels_per_degree >= pixels_per_degree)) {
    return Status::InvalidArgument(
        "max_pixels_per_degree: must be finite and >= "
        "pixels_per_degree (" +
        Num(pixels_per_degree) + "), got " + Num(max_pixels_per_degree));
  }
  if (!(std::isfinite(max_jump_m) && max_jump_m >= 0)) {
    return Status::InvalidArgument("max_jump_m: must be finite and >= 0, got " + Num(max_jump_m));
  }
  if (!(std::isfinite(max_jump_fraction) && max_jump_fraction >= 0)) {
    return Status::InvalidArgument("max_jump_fraction: must be finite and >= 0, got " +
                                   Num(max_jump_fraction));
  }
  if (max_dropout_cells < 0 || max_dropout_cells > 64) {
    return Status::InvalidArgument("max_dropout_cells: must be in [0, 64] (0: off), got " +
                                   std::to_string(max_dropout_cells));
  }
  if (!(std::isfinite(min_range_m) && min_range_m >= 0)) {
    return Status::InvalidArgument("min_range_m: must be finite and >= 0, got " + Num(min_range_m));
  }
  if (!(std::isfinite(max_range_m) && max_range_m > min_range_m)) {
    return Status::InvalidArgument("max_range_m: must be finite and > min_range_m (" +
                                   Num(min_range_m) + "), got " + Num(max_range_m));
  }
  if (!(max_fov_horizontal_deg > 0 && max_fov_horizontal_deg <= 360)) {
    return Status::InvalidArgument("max_fov_horizontal_deg: must be in (0, 360], got " +
                                   Num(max_fov_horizontal_deg));
  }
  if (!(max_fov_vertical_deg > 0 && max_fov_vertical_deg <= 180)) {
    return Status::InvalidArgument("max_fov_vertical_deg: must be in (0, 180], got " +
                                   Num(max_fov_vertical_deg));
  }
  constexpr int kMinSide = 2 * internal::kMarginPx + 1;
  if (max_width_px < kMinSide || max_width_px > 32768) {
    return Status::InvalidArgument("max_width_px: must be in [" + std::to_string(kMinSide) +
                                   ", 32768], got " + std::to_string(max_width_px));
  }
  if (max_height_px < kMinSide || max_height_px > 32768) {
    return Status::InvalidArgument("max_height_px: must be in [" + std::to_string(kMinSide) +
                                   ", 32768], got " + std::to_string(max_height_px));
  }
  return Status::Ok();
}

double RangeImageRenderer::PixelsPerDegree(const Scan& scan) const {
  if (!params_.resolution_from_sensor) return params_.pixels_per_degree;
  const double step_rad = MedianAngularSteps(scan).cell_side_rad();
  if (!(step_rad > 0)) return params_.pixels_per_degree;
  const double sensor = params_.sensor_oversampling * internal::kPi / 180.0 / step_rad;
  return std::clamp(sensor, params_.pixels_per_degree, params_.max_pixels_per_degree);
}

Result<RangeImage> RangeImageRenderer::Render(const Scan& scan, const LabelGrid& labels,
                                              const Eigen::Isometry3d& view_from_scanner) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  // Shape checks only: finiteness is checked while projecting, at no extra pass.
  if (scan.width <= 0 || scan.height <= 0) {
    return Status::InvalidArgument("scan: empty (width " + std::to_string(scan.width) +
                                   ", height " + std::to_string(scan.height) + ")");
  }
  const size_t n = static_cast<size_t>(scan.width) * static_cast<size_t>(scan.height);
  if (n > static_cast<size_t>(std::numeric_limits<int>::max())) {
    return Status::InvalidArgument("scan: " + std::to_string(n) + " cells exceed the int index");
  }
  if (scan.points.size() != n || scan.valid.size() != n) {
    return Status::InvalidArgument("scan: width*height = " + std::to_string(n) + " but " +
                                   std::to_string(scan.points.size()) + " points and " +
                                   std::to_string(scan.valid.size()) + " valid flags");
  }
  if (!labels.empty() && labels.size() != n) {
    return Status::InvalidArgument("labels: expected " + std::to_string(n) +
                                   " (scan width x height), got " + std::to_string(labels.size()));
  }
  if (!view_from_scanner.matrix().allFinite()) {
    return Status::InvalidArgument("view_from_scanner: not finite");
  }

  internal::Vertices v;
  try {
    SILHOUETTE_RETURN_IF_ERROR(
        internal::ProjectVertices(scan, labels, view_from_scanner, params_, &v));
  } catch (const cv::Exception& e) {
    return Status::Internal(std::string("RangeImageRenderer: ") + e.what());
  }
  if (v.num_drawable == 0) {
    return Status::FailedPrecondition(
        "no point left to draw: " + std::to_string(scan.CountValid()) + " valid, " +
        std::to_string(v.num_removed) + " removed as floor/ceiling/wall, " +
        std::to_string(v.num_out_of_range) + " outside [min_range_m, max_range_m]");
  }
  if (params_.snap_flying_pixels) internal::SnapFlyingPixels(scan, params_, view_from_scanner, &v);
  RangeImage image;
  image.view_from_scanner = view_from_scanner;
  image.projection = internal::FitProjection(v, params_, PixelsPerDegree(scan));
  internal::ToPixels(image.projection, &v);

  const int w = image.projection.width, h = image.projection.height;
  try {
    image.range_m.create(h, w);
    image.range_m.setTo(std::numeric_limits<float>::infinity());
    image.point_index.create(h, w);
    image.point_index.setTo(-1);
    image.gray.create(h, w);
  } catch (const cv::Exception& e) {
    return Status::ResourceExhausted("range image " + std::to_string(w) + "x" + std::to_string(h) +
                                     ": " + e.what());
  }
  std::vector<int> stand_in;
  if (params_.max_dropout_cells > 0) {
    stand_in = internal::FillDropouts(scan, params_, image.projection, &v);
  }
  internal::MeshRasteriser raster(v, image.projection, params_, image.range_m[0],
                                  image.point_index[0]);
  raster.DrawGrid(scan.width, scan.height);
  raster.SplatLoosePoints();
  if (!stand_in.empty()) internal::PointToStandIns(stand_in, &image.point_index);

  // The mesh leaves a gap where the scan jumps, but it may be narrower than a pixel
  // (rows 0.24 deg apart at 0.25 deg per pixel) and, seen from a virtual view, the near
  // side can overlap the far one. So every pixel with an 8-neighbour nearer by more
  // than the jump threshold is cleared too: the far side of each jump gets a black
  // border at least one pixel wide, and the contour follower, which links 8-neighbours,
  // never joins an object to its background.
  const float jump_m = static_cast<float>(params_.max_jump_m);
  const float jump_frac = static_cast<float>(params_.max_jump_fraction);
  // 3 x 3 minimum of the z-buffer, a row at a time from copies of the original rows (the
  // rows are rewritten below), padded with +inf.
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::vector<float> above(w, kInf), cur(w), col_min(w + 2, kInf), nearest(w);
  const std::vector<float> none(w, kInf);

  // Near = bright: the adaptive threshold (pixel on when brighter than its local mean)
  // then keeps the nearer side of every step, i.e. the object rather than the wall
  // behind it. Linear in range, as the paper's "gray value according to its distance".
  const float min_r = static_cast<float>(params_.min_range_m);
  const float scale = static_cast<float>(254.0 / (params_.max_range_m - params_.min_range_m));
  for (int row = 0; row < h; ++row) {
    float* r = image.range_m[row];
    std::memcpy(cur.data(), r, w * sizeof(float));
    const float* below = row + 1 < h ? image.range_m[row + 1] : none.data();
    for (int col = 0; col < w; ++col)
      col_min[col + 1] = std::min({above[col], cur[col], below[col]});
    for (int col = 0; col < w; ++col) {
      nearest[col] = std::min({col_min[col], col_min[col + 1], col_min[col + 2]});
    }
    const float* m = nearest.data();
    std::swap(above, cur);  // this row's original is the next row's "above"
    int* idx = image.point_index[row];
    uint8_t* g = image.gray[row];
    for (int col = 0; col < w; ++col) {
      const bool behind_jump = m[col] < r[col] - jump_m - jump_frac * m[col];
      const bool empty = r[col] == std::numeric_limits<float>::infinity() || behind_jump;
      idx[col] = behind_jump ? -1 : idx[col];
      const float range = empty ? min_r : r[col];
      // In [1, 255] up to rounding; clamped in float so the loop stays branch-free.
      const float value = std::clamp(255.5f - (range - min_r) * scale, 1.f, 255.f);
      r[col] = empty ? 0.f : range;
      g[col] = empty ? 0 : static_cast<uint8_t>(value);
    }
  }
  return image;
}

}  // namespace silhouette
