#include "silhouette/floor/floor_labeller.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "silhouette/core/simd.h"
#include "silhouette/floor/floor_refinement.h"
#include "silhouette/floor/floor_sweep.h"

// The vector helpers are internal and always inlined; their ABI is irrelevant.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace silhouette {
namespace {

using internal::Any;
using internal::kLanes;
using internal::LoadPoints;
using internal::Select;
using internal::SlowLabel;
using internal::Splat;
using internal::Sqrt;
using internal::SweepSetup;
using internal::VecB;
using internal::VecF;
using internal::VecI;

// kLanes adjacent cells of one row, as the search needs them: scanner-frame x, y, z
// (the 3D step; NaN in invalid cells, so that no distance to them passes a test),
// levelled cylindrical radius r and height h (Stiene 2006 sec. 2, p = (phi, r, z); phi
// is implicit in the column) and validity.
struct alignas(32) Block {
  VecF x, y, z, r, h;
  VecI valid;
};

// SlopeLabel() (floor_sweep.h) over kLanes lanes.
SILHOUETTE_INLINE inline VecI SlopeLabels(VecF dr, VecF dz, float tan_tau) {
  const VecI up = dr >= 0.0f;
  const VecI floor = up & (dz < tan_tau * dr);
  const VecI ceiling = ~up & (dz < -tan_tau * dr);
  const VecI object = VecI{} + static_cast<int32_t>(PointLabel::kObject);
  return (floor & static_cast<int32_t>(PointLabel::kFloor)) |
         (ceiling & static_cast<int32_t>(PointLabel::kCeiling)) | (~(floor | ceiling) & object);
}

// Labels every cell, row by row, kLanes columns at a time; the rows within max_k of the
// current one live in a ring of Blocks. Returns false when some valid point is not
// finite or lies beyond Scan::Validate()'s range (the caller then words the error).
// Each group of lanes tests k = 1, 2, ... until every lane has its smallest k whose
// valid neighbour is >= min_step away (a path-length bound that skips rows provably too
// near saved nothing here: the test it spares costs no more than the bound). Points of
// the bottom max_k rows whose search below ran out of rows look upwards (SlowLabel's
// step 2) once the ring holds the max_k rows above them. `feet`, when not null, receives
// the cells labelled floor from their nearest neighbour >= min_step below (step 1) that
// lie more than s.max_rise above it, in cell order: RejectFeetOfObjects' candidates.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
bool LabelAll(const SweepSetup& s, LabelGrid& labels, std::vector<int>* feet) {
  const Scan& scan = *s.scan;
  const int width = scan.width, height = scan.height;
  const int groups = (width + kLanes - 1) / kLanes;
  const int ring_rows = std::min(s.max_k, height - 1) + 1;
  std::vector<Block> ring(static_cast<size_t>(ring_rows) * groups);
  // Lanes of the bottom rows waiting for the upward search, per (row, group).
  const int bottom_rows = std::min(s.max_k, height);
  struct alignas(32) Waiting {
    VecI lanes;
  };
  std::vector<Waiting> waiting(static_cast<size_t>(bottom_rows) * groups);
  const VecF min_d2 = Splat(s.min_d2);
  const VecF max_range2 = Splat(1000.0f * 1000.0f);  // Scan::Validate()'s default range
  const VecF nan = Splat(std::numeric_limits<float>::quiet_NaN());
  VecI bad{};
  // Ring row holding `row` (within ring_rows of the current row).
  auto ring_row = [&](int row) SILHOUETTE_INLINE {
    return &ring[static_cast<size_t>(row % ring_rows) * groups];
  };
  // below[k]: the ring row holding row - k, for k = 0..max_k.
  std::vector<Block*> below(static_cast<size_t>(ring_rows));

  auto store = [&](int row, int g, VecI label) SILHOUETTE_INLINE {
    const int c0 = g * kLanes;
    const int lanes = std::min(kLanes, width - c0);
    const size_t i0 = static_cast<size_t>(row) * width + c0;
    // Labels are 0..3: the low byte of each lane is the label.
    typedef uint8_t Bytes32 __attribute__((vector_size(4 * kLanes)));
    const Bytes32 all = reinterpret_cast<Bytes32>(label);
    const VecB bytes = __builtin_shufflevector(all, all, 0, 4, 8, 12, 16, 20, 24, 28);
    if (lanes == kLanes) {
      std::memcpy(&labels[i0], &bytes, sizeof(bytes));
    } else {
      std::memcpy(&labels[i0], &bytes, static_cast<size_t>(lanes));
    }
  };
  // Upward search for the waiting lanes of (row, g), over rows row+1..row+up_k.
  auto look_up = [&](int row, int g, int up_k) SILHOUETTE_INLINE {
    VecI pending = waiting[static_cast<size_t>(row) * groups + g].lanes;
    if (!Any(pending)) return;
    const Block& b = ring_row(row)[g];
    const VecI asked = pending;
    VecF nr{}, nh{};
    for (int k = 1; k <= up_k && Any(pending); ++k) {
      const Block& q = ring_row(row + k)[g];
      const VecF ex = b.x - q.x, ey = b.y - q.y, ez = b.z - q.z;
      const VecI hit = pending & (ex * ex + ey * ey + ez * ez >= min_d2);
      nr = Select(hit, q.r, nr);
      nh = Select(hit, q.h, nh);
      pending &= ~hit;
    }
    const VecI label = SlopeLabels(nr - b.r, nh - b.h, s.tan_tau);
    const int c0 = g * kLanes;
    const int lanes = std::min(kLanes, width - c0);
    for (int l = 0; l < lanes; ++l) {
      if (!asked[l]) continue;
      labels[static_cast<size_t>(row) * width + c0 + l] =
          pending[l] ? SlowLabel(s, row, c0 + l) : static_cast<PointLabel>(label[l]);
    }
  };

  for (int row = 0; row < height; ++row) {
    const int max_k = std::min(s.max_k, row);
    for (int k = 0; k <= max_k; ++k) below[k] = ring_row(row - k);
    for (int g = 0; g < groups; ++g) {
      const int c0 = g * kLanes;
      const int lanes = std::min(kLanes, width - c0);
      const size_t i0 = static_cast<size_t>(row) * width + c0;
      Block& b = below[0][g];

      // Load and level this row's cells.
      VecF x{}, y{}, z{};
      VecI valid{};
      if (lanes == kLanes) {
        LoadPoints(&scan.points[i0], &x, &y, &z);
        // Each lane tests its own byte of the 8 validity flags.
        uint32_t half[2];
        std::memcpy(half, &scan.valid[i0], sizeof(half));
        const VecI flags = {static_cast<int32_t>(half[0]), static_cast<int32_t>(half[0]),
                            static_cast<int32_t>(half[0]), static_cast<int32_t>(half[0]),
                            static_cast<int32_t>(half[1]), static_cast<int32_t>(half[1]),
                            static_cast<int32_t>(half[1]), static_cast<int32_t>(half[1])};
        constexpr int32_t kByte3 = static_cast<int32_t>(0xFF000000u);
        const VecI byte_of_lane = {0xFF, 0xFF00, 0xFF0000, kByte3, 0xFF, 0xFF00, 0xFF0000, kByte3};
        valid = (flags & byte_of_lane) != 0;
      } else {
        for (int l = 0; l < lanes; ++l) {
          x[l] = scan.points[i0 + l].x();
          y[l] = scan.points[i0 + l].y();
          z[l] = scan.points[i0 + l].z();
          valid[l] = scan.valid[i0 + l] ? -1 : 0;
        }
      }
      bad |= valid & ~(x * x + y * y + z * z <= max_range2);  // NaN and inf fail too
      b.x = x = Select(valid, x, nan);
      b.y = y = Select(valid, y, nan);
      b.z = z = Select(valid, z, nan);
      b.valid = valid;
      const VecF lx = s.level[0][0] * x + s.level[0][1] * y + s.level[0][2] * z;
      const VecF ly = s.level[1][0] * x + s.level[1][1] * y + s.level[1][2] * z;
      b.r = Sqrt(lx * lx + ly * ly);
      b.h = s.level[2][0] * x + s.level[2][1] * y + s.level[2][2] * z;
      // The ring now holds the s.max_k rows above a bottom row: its upward search.
      if (row >= s.max_k && row - s.max_k < bottom_rows) look_up(row - s.max_k, g, s.max_k);
      if (!Any(valid)) continue;

      VecI pending = valid;
      VecF nr{}, nh{};
      for (int k = 1; k <= max_k; ++k) {
        const Block& q = below[k][g];
        const VecF ex = x - q.x, ey = y - q.y, ez = z - q.z;
        const VecI hit = pending & (ex * ex + ey * ey + ez * ez >= min_d2);
        nr = Select(hit, q.r, nr);
        nh = Select(hit, q.h, nh);
        pending &= ~hit;
        if (!Any(pending)) break;
      }
      VecI label = (valid & ~pending) & SlopeLabels(b.r - nr, b.h - nh, s.tan_tau);
      if (feet) {
        const VecI rise =
            (label == static_cast<int32_t>(PointLabel::kFloor)) & (b.h - nh > s.max_rise);
        if (Any(rise)) {
          for (int l = 0; l < lanes; ++l) {
            if (rise[l]) feet->push_back(static_cast<int>(i0) + l);
          }
        }
      }
      if (Any(pending)) {
        if (row < s.max_k) {
          // The sweep began before max_k rows: look upwards later (step 2).
          waiting[static_cast<size_t>(row) * groups + g].lanes = pending;
        } else {
          // max_k rows searched: the farthest valid point seen below (step 3).
          VecF best = Splat(-1.0f);
          VecI none_below = pending;
          for (int k = 1; k <= max_k; ++k) {
            const Block& q = below[k][g];
            const VecF ex = x - q.x, ey = y - q.y, ez = z - q.z;
            const VecF d2 = ex * ex + ey * ey + ez * ez;
            const VecI farther = pending & (d2 > best);  // false for NaN
            best = Select(farther, d2, best);
            nr = Select(farther, q.r, nr);
            nh = Select(farther, q.h, nh);
            none_below &= ~farther;
          }
          label = Select(pending & ~none_below, SlopeLabels(b.r - nr, b.h - nh, s.tan_tau), label);
          // Nothing valid within max_k rows below (after a gap): steps 2 and 4.
          for (int l = 0; l < lanes; ++l) {
            if (none_below[l]) label[l] = static_cast<int32_t>(SlowLabel(s, row, c0 + l));
          }
        }
      }
      store(row, g, label);
    }
  }
  // Bottom rows whose max_k rows above were never all loaded (short scans).
  for (int row = std::max(0, height - s.max_k); row < bottom_rows; ++row) {
    for (int g = 0; g < groups; ++g) look_up(row, g, height - 1 - row);
  }
  return !Any(bad);
}

}  // namespace

Status FloorLabeller::Params::Validate() const {
  const double t = tau.radians();
  if (!(t > 0.0 && t < std::numbers::pi / 2)) {
    return Status::InvalidArgument(
        "FloorLabeller.Params.tau: must lie in (0, 90) deg so that the floor and ceiling "
        "sectors do not overlap, got " +
        std::to_string(tau.degrees()) + " deg");
  }
  if (!(min_step_m >= 0.0 && std::isfinite(min_step_m))) {
    return Status::InvalidArgument(
        "FloorLabeller.Params.min_step_m: must be finite and >= 0, got " +
        std::to_string(min_step_m));
  }
  if (max_step_rows < 1) {
    return Status::InvalidArgument("FloorLabeller.Params.max_step_rows: must be >= 1, got " +
                                   std::to_string(max_step_rows));
  }
  if (!(max_foot_rise_m >= 0.0)) {
    return Status::InvalidArgument(
        "FloorLabeller.Params.max_foot_rise_m: must be >= 0 (infinity: off), got " +
        std::to_string(max_foot_rise_m));
  }
  if (!(min_ceiling_height_m >= 0.0 && std::isfinite(min_ceiling_height_m))) {
    return Status::InvalidArgument(
        "FloorLabeller.Params.min_ceiling_height_m: must be finite and >= 0 (0: off), got " +
        std::to_string(min_ceiling_height_m));
  }
  if (noise_window < 0) {
    return Status::InvalidArgument(
        "FloorLabeller.Params.noise_window: must be >= 0 (0: off), got " +
        std::to_string(noise_window));
  }
  const GroundPlanes& g = ground_planes;
  if (g.tile_rows < 0) {
    return Status::InvalidArgument(
        "FloorLabeller.Params.ground_planes.tile_rows: must be >= 0 (0: off), got " +
        std::to_string(g.tile_rows));
  }
  if (g.tile_rows > 0) {
    if (g.tile_cols < 1) {
      return Status::InvalidArgument(
          "FloorLabeller.Params.ground_planes.tile_cols: must be >= 1, got " +
          std::to_string(g.tile_cols));
    }
    if (!(g.max_residual_m > 0.0 && std::isfinite(g.max_residual_m))) {
      return Status::InvalidArgument(
          "FloorLabeller.Params.ground_planes.max_residual_m: must be finite and > 0, got " +
          std::to_string(g.max_residual_m));
    }
    if (g.min_points < 3) {
      return Status::InvalidArgument(
          "FloorLabeller.Params.ground_planes.min_points: must be >= 3, got " +
          std::to_string(g.min_points));
    }
    if (!(g.max_gradient >= 0.0)) {
      return Status::InvalidArgument(
          "FloorLabeller.Params.ground_planes.max_gradient: must be >= 0, got " +
          std::to_string(g.max_gradient));
    }
  }
  return Status::Ok();
}

FloorLabeller::Params FloorLabeller::Params::KittiHdl64() {
  Params p;
  p.min_step_m = 0.3;
  p.max_foot_rise_m = 0.15;
  p.ground_planes.tile_rows = 4;
  p.ground_planes.tile_cols = 32;
  p.ground_planes.max_residual_m = 0.3;
  p.noise_window = 0;
  return p;
}

Result<LabelGrid> FloorLabeller::Label(const Scan& scan) const {
  // Levelling: the world z of a point and its horizontal distance from the scanner's
  // vertical axis do not depend on yaw, so rotating by the full orientation removes
  // exactly roll and pitch. (A non-finite pose is refused below, before it is used.)
  Eigen::Matrix3f level = Eigen::Matrix3f::Identity();
  if (params_.level_with_pose && scan.pose.orientation.coeffs().allFinite() &&
      scan.pose.orientation.norm() >= 1e-6) {
    level = scan.pose.orientation.normalized().toRotationMatrix().cast<float>();
  }
  return LabelLevelled(scan, level);
}

Result<LabelGrid> FloorLabeller::Label(const Scan& scan,
                                       const Eigen::Quaterniond& levelled_from_scanner) const {
  if (!levelled_from_scanner.coeffs().allFinite() || levelled_from_scanner.norm() < 1e-6) {
    return Status::InvalidArgument("levelled_from_scanner: not a finite, non-zero quaternion");
  }
  return LabelLevelled(scan, levelled_from_scanner.normalized().toRotationMatrix().cast<float>());
}

Result<LabelGrid> FloorLabeller::LabelLevelled(const Scan& scan,
                                               const Eigen::Matrix3f& level) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  // Scan::Validate() costs about a fifth of the labelling, so its checks are made
  // inline (structure here, points in LabelAll) and it runs only to word an error.
  const size_t n = static_cast<size_t>(std::max(scan.width, 0)) * std::max(scan.height, 0);
  if (scan.width <= 0 || scan.height <= 0 || scan.points.size() != n || scan.valid.size() != n ||
      !scan.pose.position.allFinite() || !scan.pose.orientation.coeffs().allFinite() ||
      scan.pose.orientation.norm() < 1e-6) {
    Status st = scan.Validate();
    return st.ok() ? Status::Internal("FloorLabeller: scan structure checks disagree") : st;
  }

  SweepSetup s;
  s.scan = &scan;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) s.level[a][b] = level(a, b);
  }
  s.tan_tau = static_cast<float>(std::tan(params_.tau.radians()));
  s.min_d2 = static_cast<float>(params_.min_step_m * params_.min_step_m);
  s.max_k = params_.max_step_rows;

  LabelGrid labels(n, PointLabel::kInvalid);
  const bool feet = std::isfinite(params_.max_foot_rise_m);
  s.max_rise = feet ? static_cast<float>(params_.max_foot_rise_m) : 0.0f;
  std::vector<int> candidates;
  if (!LabelAll(s, labels, feet ? &candidates : nullptr)) {
    SILHOUETTE_RETURN_IF_ERROR(scan.Validate());
  }
  if (feet) internal::RejectFeetOfObjects(s, candidates, labels);
  if (params_.ground_planes.tile_rows > 0) {
    internal::RejectAboveGroundPlanes(s, params_.ground_planes, labels);
  }
  if (params_.min_ceiling_height_m > 0) {
    internal::RejectLowCeiling(s, params_.min_ceiling_height_m, labels);
  }
  if (params_.noise_window > 0) internal::RejectNoiseLabels(scan, params_.noise_window, labels);
  return labels;
}

}  // namespace silhouette
