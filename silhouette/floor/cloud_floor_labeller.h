// Floor labels for an unorganized point list, one per point (a spinning lidar's scan as
// stored, e.g. KITTI's .bin): ScanOrganizer arranges the points into a grid, whose
// columns FloorLabeller takes as the paper's sweeps (Stiene 2006 sec. 2), and every
// point gets a label:
//  - the label of its cell, when the grid kept it;
//  - when a nearer point of the same cell took the cell, the label of the grid point
//    nearest to it (3D) among the cells of its row within spare_columns columns either
//    side, its own included: the points its ring measured beside it.
// Immutable after construction: Label() may run on many threads at once.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "silhouette/core/result.h"
#include "silhouette/floor/floor_labeller.h"
#include "silhouette/scan/organizer.h"
#include "silhouette/scan/scan.h"

namespace silhouette {

class CloudFloorLabeller {
 public:
  struct Params {
    ScanOrganizer::Params organizer;
    FloorLabeller::Params labeller;
    // Cells either side searched for a point the grid did not keep (ours). 0 gives it
    // its cell's label, that of a nearer surface when the two straddle an edge. On the
    // SemanticKITTI scan, where the grid keeps 89.5 % of the points (KittiHdl64()):
    // floor F1 0.981 with 0, 0.984 with 1, 0.986 with 4, 0.987 with 8; each column
    // either side costs ~0.05 ms there.
    int spare_columns = 4;
    // OK, or InvalidArgument naming the bad field (here or in the nested Params).
    Status Validate() const;
    // FloorLabeller::Params::KittiHdl64() with the automatic grid.
    static Params KittiHdl64();
  };

  explicit CloudFloorLabeller(const Params& params) : params_(params) {}

  // One label per point: kInvalid for non-finite and (0, 0, 0) points. `pose` is the
  // scanner's (levels the scan when params.labeller.level_with_pose). InvalidArgument
  // for bad Params, no usable point, or points the labeller refuses (beyond 1000 m).
  Result<std::vector<PointLabel>> Label(const std::vector<Eigen::Vector3f>& points,
                                        const Pose& pose = Pose{}) const;

 private:
  Params params_;
};

}  // namespace silhouette
