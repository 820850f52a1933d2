#include "silhouette/floor/floor_sweep.h"

namespace silhouette::internal {

int Search(const SweepSetup& s, const Eigen::Vector3f& p, int row, int col, int dir,
           bool* far_enough, bool* cut_short) {
  const Scan& scan = *s.scan;
  int best = -1;
  float best_d2 = -1.0f;
  *far_enough = false;
  *cut_short = false;
  for (int k = 1; k <= s.max_k; ++k) {
    const int q = row + dir * k;
    if (q < 0 || q >= scan.height) {
      *cut_short = true;
      break;
    }
    const size_t j = static_cast<size_t>(q) * scan.width + col;
    if (!scan.valid[j]) continue;
    const float d2 = SquaredStep(p, scan.points[j]);
    if (d2 >= s.min_d2) {
      *far_enough = true;
      return q;
    }
    if (d2 > best_d2) {
      best_d2 = d2;
      best = q;
    }
  }
  return best;
}

// The whole neighbour rule, plainly, on the scan itself; the vectorised labeller
// uses it for the rare points its search leaves open. In order:
//  1. the nearest valid point at least min_step below, within max_step_rows;
//  2. when the sweep begins before that (its lowest points) or nothing valid lies
//     within max_step_rows below (the first point after a gap): the nearest such point
//     above, the slope taken from the point up to it (the lower-to-upper orientation
//     of the paper's equation kept);
//  3. the farthest valid point seen below ("beyond max_step_rows", the header);
//  4. the farthest seen above;
//  5. none at all (an isolated point): object, no slope, so it stays visible.
PointLabel SlowLabel(const SweepSetup& s, int row, int col) {
  const Scan& scan = *s.scan;
  const Eigen::Vector3f& p = scan.points[static_cast<size_t>(row) * scan.width + col];
  bool below_far = false, below_cut = false, above_far = false, above_cut = false;
  const int below = Search(s, p, row, col, -1, &below_far, &below_cut);
  int q = below;
  bool up = false;
  if (!below_far && (below_cut || below < 0)) {
    const int above = Search(s, p, row, col, +1, &above_far, &above_cut);
    if (above_far || below < 0) {
      q = above;
      up = true;
    }
  }
  if (q < 0) return PointLabel::kObject;
  float pr, ph, qr, qh;
  Levelled(s, p, &pr, &ph);
  Levelled(s, scan.points[static_cast<size_t>(q) * scan.width + col], &qr, &qh);
  return up ? SlopeLabel(qr - pr, qh - ph, s.tan_tau) : SlopeLabel(pr - qr, ph - qh, s.tan_tau);
}

PointLabel SlopeLabelAbove(const SweepSetup& s, int row, int col) {
  const Scan& scan = *s.scan;
  const Eigen::Vector3f& p = scan.points[static_cast<size_t>(row) * scan.width + col];
  bool far_enough = false, cut_short = false;
  const int above = Search(s, p, row, col, +1, &far_enough, &cut_short);
  if (above < 0) return PointLabel::kFloor;
  float pr, ph, qr, qh;
  Levelled(s, p, &pr, &ph);
  Levelled(s, scan.points[static_cast<size_t>(above) * scan.width + col], &qr, &qh);
  return SlopeLabel(qr - pr, qh - ph, s.tan_tau);
}

}  // namespace silhouette::internal
