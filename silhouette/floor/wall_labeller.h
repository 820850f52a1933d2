// Marks the points of walls (ours, beyond Stiene 2006, whose sec. 2 removes only floor and
// ceiling): large vertical planes, as the building's structure rather than objects. A
// person or a chair standing against a wall meets it without a depth jump along its side,
// so the range image draws the two as one surface and the contour stage sees one region:
// the person is lost in the wall. With the wall's points removed before rendering, as the
// floor's are, the person's outline is its own. The test is by extent, not by shape: a
// plane at least min_width_m wide and min_height_m tall, taller and wider than any person,
// is structure; a cupboard front of that size goes with it.
//
// The method, after the region-wise plane fits of range-image segmentation: the grid is
// cut into tiles; a plane is fitted (least squares) to each tile's object points; the
// tiles whose fit is flat and vertical are joined with their 4-neighbours on the same
// plane into regions; a region large enough is a wall; and every object point of a wall
// tile or of a tile beside one that lies within the band of the wall's plane becomes
// PointLabel::kWall. Immutable after construction: Label() may run on many threads.
#pragma once

#include <Eigen/Core>

#include "silhouette/core/angle.h"
#include "silhouette/core/result.h"
#include "silhouette/scan/scan.h"

namespace silhouette {

class WallLabeller {
 public:
  struct Params {
    // Off: no point becomes wall (the paper's labels).
    bool enabled = true;
    // Tile size in grid cells. In cells rather than metres, as the floor's ground planes:
    // a tile then holds the same number of points at every range. 8 x 8 cells of a
    // 361 x 500 tilting scan are about 4 x 2 deg, 0.3 x 0.15 m at 4 m: small enough that
    // a tile rarely straddles a person's edge and the wall behind it.
    int tile_rows = 8;
    int tile_cols = 8;
    // A tile with fewer valid object points than this fits no plane (a tile cut by the
    // floor, by dropouts or by a depth edge at its border). Half of 8 x 8.
    int min_tile_points = 32;
    // Flatness: the RMS distance of a tile's points from its plane at most max_rms_m +
    // rms_per_m x range (range noise grows with range: 1 cm + 2.5 mm/m for the 3DLS,
    // more for a depth camera far out), and at most max_rms_ratio of its spread within
    // the plane (a tile that is nearly a line has no trustworthy normal).
    double max_rms_m = 0.02;
    double rms_per_m = 0.005;
    double max_rms_ratio = 0.5;
    // Vertical: the tile's normal at most this far from horizontal in the levelled frame.
    // Leaves room for a scan levelled from its support plane (a few deg off) and noise.
    Angle max_tilt = Degrees(12);
    // Two neighbouring tiles lie on one plane when their normals differ by at most this
    // and each centroid lies within max_offset_m of the other's plane.
    Angle max_normal_change = Degrees(12);
    double max_offset_m = 0.06;
    // A region is a wall when it spans at least this much along the floor and up: wider
    // and taller than a person (a person with arms out, a child on a chair), so that no
    // object of a room of people is one.
    double min_width_m = 1.5;
    double min_height_m = 1.5;
    // A point of a wall tile or of a tile beside one becomes wall when it lies within
    // band_m + band_per_m x range of the wall's plane: about 3 sigma of the range noise
    // above, and the mixed pixels where the wall meets what stands against it.
    double band_m = 0.05;
    double band_per_m = 0.0075;

    // OK, or InvalidArgument naming the bad field.
    Status Validate() const;
  };

  explicit WallLabeller(const Params& params) : params_(params) {}

  // Turns the object points of walls in `labels` (one per cell of `scan`, as the floor
  // labeller returns them) into PointLabel::kWall; floor, ceiling and invalid cells stay.
  // `up` is the direction of gravity's opposite in the scanner frame (the levelled
  // frame's z). Returns the number of points labelled wall. InvalidArgument for labels
  // of another size, a non-finite or zero `up`, or bad Params.
  Result<int> Label(const Scan& scan, const Eigen::Vector3f& up, LabelGrid& labels) const;

  const Params& params() const { return params_; }

 private:
  Params params_;
};

}  // namespace silhouette
