// Marks every point of an organized scan as floor, object or ceiling from the slope to
// its lower neighbour in the same vertical sweep (Stiene 2006 sec. 2, after Wulf et al.):
//   alpha = atan2(z_j - z_{j-k}, r_j - r_{j-k}) in [-pi/2, 3pi/2),
//   alpha < tau: floor;  tau <= alpha <= pi - tau: object;  alpha > pi - tau: ceiling,
// with (r, z) the cylindrical radius and height of each point in the levelled scanner
// frame; optionally two refinements of ours (Params). Immutable after construction:
// Label() may run on many threads at once.
#pragma once

#include <limits>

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

    // Two refinements beyond the paper, ours, off by default (the labels are then the
    // paper's rule above). They run after it, in this order, and only turn floor into
    // object; the low-ceiling and noise rules below follow them. Measured on the SemanticKITTI scan
    // with min_step 0.3 m, every point scored (tests/floor/floor_labeller_kitti_test.cc): floor F1
    // 0.980 without them, 0.983 with either, 0.986 with both; on the generated 3DLS scans of
    // tests/floor (paper's min_step) floor precision rises slightly and recall stays (F1 0.9933 to
    // 0.9936 over 20 demo scans).
    //
    // Foot of objects. A floor point whose slope up to its neighbour above (the
    // nearest valid point >= min_step above) is not floor stands at the foot of
    // something; it stays floor only if it lies at most this much above the neighbour
    // below that its slope was taken to, else it is the object's lowest point: far
    // out, a sweep's neighbours are metres apart and a slope under tau passes the
    // first metre of a wall. Infinity: off. Smaller also loses ground that rises just
    // in front of an object.
    double max_foot_rise_m = std::numeric_limits<double>::infinity();
    // Local ground planes (after the region-wise plane fits of ground segmentation for
    // lidar, e.g. Patchwork++): the grid is cut into tiles; in each, a plane h = a +
    // b x + c y (levelled frame) is fitted by least squares to the floor points of the
    // tile and its 8 neighbours, then refitted without those farther than
    // max_residual_m from it; floor points more than max_residual_m above their tile's
    // plane become object (car roofs, the lower parts of things seen past an occluder,
    // whose slope to a much nearer neighbour below is flat).
    struct GroundPlanes {
      // Tile size in grid cells; tile_rows = 0: off. In cells rather than metres, so
      // that tiles follow the scanner's sampling: a multi-beam lidar's rows are metres
      // apart far out, and a tile of 4 rows grows with range as the ground thins.
      int tile_rows = 0;
      int tile_cols = 32;
      // Height above the plane beyond which floor points are rejected, and the half
      // width of the refit's inlier band. Smaller rejects more object bottoms and more
      // rough ground (KITTI: 0.2 m loses as much recall as it gains precision).
      double max_residual_m = 0.3;
      // Fewer floor points than this (tile and neighbours) fit no plane; labels stay.
      int min_points = 10;
      // A plane steeper than this gradient |(b, c)| is not ground; labels stay.
      double max_gradient = 0.5;
    };
    GroundPlanes ground_planes;

    // Low ceilings (ours). A ceiling point lower than this above the floor (the median
    // levelled height of the scan's floor points), or not above the scanner, becomes
    // object: where a beam straddles an object's edge its return lands between the
    // object and what lies behind (a mixed pixel), consecutive returns of a sweep then
    // jump back and forth by up to metres in range and little in height, and the slope
    // between them falls into the floor and ceiling sectors; the floor's are caught by
    // the support plane (Segmenter::Params::max_height_above_support_m), the ceiling's
    // by this. 2 m: a door's height, above any standing person, under any room's
    // ceiling. 0: off.
    double min_ceiling_height_m = 2.0;

    // Noise labels (ours). A floor or ceiling point becomes object when most of the
    // nearest noise_window valid points below it in its sweep, and most of those above
    // it, are object: on a wall or a person the neighbour at min_step is often picked
    // because range noise put it there, and its slope then falls into the floor or
    // ceiling sector by chance (a point pushed back reads as floor, the one above it,
    // sloping back down to it, as ceiling; mixed pixels along an object's edges do the
    // same), and the renderer would punch a hole into the object for each. Only this
    // direction: an object point amid floor (a tilted floor's noise, a small object
    // far out) stays object. Floor seen between two parts of one object (under a
    // chair's seat) for fewer than noise_window points lies behind the object, where
    // the renderer's jump rule separates it anyway. 0: off (the paper's labels).
    int noise_window = 8;

    // OK, or InvalidArgument naming the bad field.
    Status Validate() const;

    // Our setting for a car-mounted 64-beam lidar (KITTI's Velodyne HDL-64E, 1.73 m up,
    // rings ~0.4 deg apart), chosen on the one SemanticKITTI scan of the tests (no
    // held-out scan): the paper's tau; min_step 0.3 m, since adjacent rings near the
    // car are 5 cm apart on the ground and their heights differ by +-2 cm (per-laser
    // calibration), so the paper's 5 cm step makes the slope noise; max_foot_rise
    // 0.15 m (a kerb); ground planes of 4 rows x 32 columns (about 1.7 x 5.7 deg) and
    // 0.3 m; no noise labels (noise_window 0: the ground seen between two cars by a
    // sweep is a few rings, which the rule would lose).
    static Params KittiHdl64();
  };

  explicit FloorLabeller(const Params& params) : params_(params) {}

  // One label per cell, same grid as `scan`; invalid points are kInvalid. The lowest
  // valid point of a sweep, which has no neighbour below, takes the slope to its
  // neighbour above; so do the points above it for which the sweep begins before a
  // neighbour min_step_m away is found, when such a neighbour lies above (else the
  // farthest one seen below). Requires a scan that passes Scan::Validate(); otherwise
  // returns InvalidArgument.
  Result<LabelGrid> Label(const Scan& scan) const;
  // As Label(scan), but levelled by the rotation `levelled_from_scanner` instead of the
  // pose (level_with_pose is then not read): for a scan whose gravity comes from
  // elsewhere, e.g. its support plane (support_plane.h). InvalidArgument also for a
  // non-finite or zero quaternion.
  Result<LabelGrid> Label(const Scan& scan, const Eigen::Quaterniond& levelled_from_scanner) const;

 private:
  Result<LabelGrid> LabelLevelled(const Scan& scan, const Eigen::Matrix3f& level) const;

  Params params_;
};

}  // namespace silhouette
