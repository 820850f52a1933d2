// Marks every point of an organized scan as floor, object or ceiling from the slope to
// its lower neighbour in the same vertical sweep (Stiene 2006 sec. 2, after Wulf et al.):
//   alpha = atan2(z_j - z_{j-k}, r_j - r_{j-k}) in [-pi/2, 3pi/2),
//   alpha < tau: floor;  tau <= alpha <= pi - tau: object;  alpha > pi - tau: ceiling,
// with (r, z) the cylindrical radius and height of each point in the levelled scanner
// frame. Immutable after construction: Label() may run on many threads at once.
#pragma once

#include "silhouette/core/angle.h"
#include "silhouette/core/result.h"
#include "silhouette/scan/scan.h"

namespace silhouette {

class FloorLabeller {
 public:
  struct Params {
    // Slope under which a point is floor (over 180 deg - tau: ceiling). Paper value
    // (sec. 2). Larger accepts rougher or steeper ground but swallows low obstacles.
    Angle tau = Degrees(20);
    // Shortest 3D step to the neighbour used for the slope: the neighbour step k grows
    // until the neighbour is at least this far away, since at close range adjacent
    // points are millimetres apart and their slope is mostly range noise. Our reading
    // of "nearest neighbour below" (the paper gives no value).
    double min_step_m = 0.05;
    // Largest k tried; beyond it the point is labelled from the farthest neighbour seen.
    int max_step_rows = 32;
    // Rotate points by the roll and pitch of scan.pose before taking (r, z), so a
    // scanner mounted tilted still sees a level floor as level. Yaw is irrelevant.
    bool level_with_pose = true;
    // OK, or InvalidArgument naming the bad field.
    Status Validate() const;
  };

  explicit FloorLabeller(const Params& params) : params_(params) {}

  // One label per cell, same grid as `scan`; invalid points are kInvalid. The lowest
  // valid point of a sweep, which has no neighbour below, takes the slope to its
  // neighbour above; so do the points above it for which the sweep begins before a
  // neighbour min_step_m away is found, when such a neighbour lies above (else the
  // farthest one seen below). Requires a scan that passes Scan::Validate(); otherwise
  // returns InvalidArgument.
  Result<LabelGrid> Label(const Scan& scan) const;

 private:
  Params params_;
};

}  // namespace silhouette
