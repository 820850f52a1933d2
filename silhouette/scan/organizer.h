// Turns a point list into the organized grid the pipeline needs, and fixes the row
// order of grids that arrive upside down (camera-style clouds store the top row first).
// ScanOrganizer is immutable after construction: Organize() may run on many threads.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "silhouette/core/angle.h"
#include "silhouette/core/result.h"
#include "silhouette/scan/scan.h"

namespace silhouette {

class ScanOrganizer {
 public:
  struct Params {
    // Grid columns over the azimuth range of the points. 0: chosen from the data. For
    // a list in scan order, one column per sample: the azimuth extent over the median
    // azimuth step between successive points (lines across), or over the median
    // advance between sweeps (sweeps up or down). Otherwise so that a cell holds
    // about one point (sqrt of the point count, scaled by the angular aspect).
    int columns = 0;
    // Grid rows over the elevation range. 0: chosen from the data: the ring count of
    // a spinning multi-beam lidar (KITTI: 64), the elevation extent over the median
    // elevation step for sweeps up or down, else the point count over the columns.
    int rows = 0;
    // OK, or InvalidArgument naming the bad field (negative, or a grid above
    // kMaxGridCells).
    Status Validate() const;
  };
  // Caps the grid (about 220 MB of points and flags) against absurd parameters.
  static constexpr int64_t kMaxGridCells = int64_t{1} << 24;

  explicit ScanOrganizer(const Params& params) : params_(params) {}

  // Bins points by azimuth (atan2(y, x)) and elevation (atan2(z, hypot(x, y))) into a
  // grid with rising elevation by row and rising azimuth by column; where several
  // points fall in one cell the nearest is kept (it occludes the others). Non-finite
  // and (0,0,0) points are dropped, but keep their place in the list's order.
  // The list order is used when it is a scanner's order (the paper is silent; our
  // reading of the 3DLS layout, sec. 1.2):
  //  - both sizes 0 and equal-length sweeps separated by jumps (3DTK-style 2D line
  //    scanners): the grid is the sweeps as written (column order too), a sweep per
  //    row when it runs across, per column when it runs up or down; then
  //    OrientRowsUpward;
  //  - rows 0 and >= 4 whole revolutions one way (spinning lidar, list ring by ring):
  //    one row per ring, ordered by the ring's median elevation, instead of elevation
  //    bins that the rings' parallax-smeared elevations would straddle.
  // Angles are computed in float to 2e-7 rad; the medians above are taken over at most
  // a few thousand values sampled at random gaps (fixed seed) from longer lists, so a
  // size chosen from a long list may differ by a cell from the exact median's.
  // cell_of_point, when not null, receives for each point of the list the cell it was
  // binned into (the grid holds it there, or a nearer point), -1 for unusable points.
  // Pose is identity. Returns InvalidArgument when no point is usable or params are bad.
  Result<Scan> Organize(const std::vector<Eigen::Vector3f>& points,
                        std::vector<int>* cell_of_point = nullptr) const;

 private:
  Params params_;
};

// Flips the rows of an organized scan in place when its mean elevation falls with the
// row index, so that row 0 is the lowest, as Scan requires. Returns whether it flipped
// (callers holding indices into the original layout remap them). Only meaningful for
// REP-103 coordinates (z up): convert optical-frame clouds first.
bool OrientRowsUpward(Scan& scan);

// Where each point of a file went, for readers that report it (cell_of_file_point):
// the cells of a width x height grid stored row by row, after OrientRowsUpward
// returned `rows_flipped`.
std::vector<int> StoredGridCells(int width, int height, bool rows_flipped);

// Remaps cell indices of a width x height grid whose rows were just reversed; -1 (no
// cell) stays -1.
void FlipCellRows(int width, int height, std::vector<int>& cells);

// Re-expresses a camera-optical-frame scan (z forward, x right, y down: PCL's Kinect
// clouds, e.g. template_alignment/person.pcd) in REP-103 (x forward, y left, z up):
// p' = (z, -x, -y); then OrientRowsUpward. The pose's orientation:
//  - identity (within 1e-9 rad; PCD's default VIEWPOINT, i.e. no pose known) stays
//    identity: the sensor's REP-103 frame is taken as level (z up), as the floor
//    labeller's levelling assumes. World points then turn with the points (the old
//    world was the optical frame itself, z forward, which nothing downstream can use);
//  - any other (a real world_from_optical) becomes world_from_rep103 =
//    world_from_optical * optical_from_rep103, so world points do not move. A
//    non-finite or zero quaternion is composed too and stays invalid (Scan::Validate).
// The position is kept in both cases. The readers keep coordinates as stored; clients
// expose this as an option ("--optical-frame"). `cells`, when not null, holds cell
// indices into the scan passed in (a reader's cell_of_file_point) and is remapped when
// the rows are flipped.
Scan ConvertOpticalToRep103(Scan scan, std::vector<int>* cells = nullptr);

}  // namespace silhouette
