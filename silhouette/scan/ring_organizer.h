// Organizes a spinning lidar's point list by each point's beam id (the `ring` field the
// Velodyne and Ouster ROS drivers publish): one row per ring, columns over azimuth.
// Unlike ScanOrganizer's elevation bins and ring detection, this fits any beam layout
// and any point order: two stacked units that tilt differently merged into one list
// (Argoverse 2), firing order, rings interleaved or shuffled.
// RingOrganizer is immutable after construction: Organize() may run on many threads.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "silhouette/core/result.h"
#include "silhouette/scan/ring_viewpoint.h"
#include "silhouette/scan/scan.h"

namespace silhouette {

class RingOrganizer {
 public:
  struct Params {
    // Grid columns over the azimuth range of the points. 0: chosen from the data: the
    // azimuth extent over the median azimuth step within a ring (one column per firing,
    // so that the rings line up by azimuth), raised where most of the rings' crowded
    // stretches need more (up to twice that; see ring_organizer.cc) and to the fullest
    // ring's point count, so that every point can have a cell of its own near its
    // azimuth. A smaller value gives a coarser grid; a ring with more points than
    // columns then keeps the nearest point of a cell.
    int columns = 0;
    // Where the sensor sits in the points' frame; angles are measured from here. Zero
    // for a list in the scanner's own frame (Scan's contract). A list in a vehicle frame
    // (Argoverse 2: the ego frame, its upper unit near (1.35, 0, 1.64)) sees its rings
    // with parallax from the origin: nearby ground returns of different beams share
    // elevations and a ring's azimuth steps crowd, which costs row order and cells.
    // The points themselves are kept as given.
    Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();
    // With the viewpoint left at zero, find it from the rings (ring_viewpoint.h): the
    // centre from which each ring keeps one elevation, kept only where it explains the
    // rings far better than the origin, so a list in the sensor's frame is organized as
    // before. On the Argoverse 2 sweeps it finds (1.40, 0.01, 1.58) (the upper unit sits
    // near (1.35, 0, 1.64)): 1819 columns instead of 2342, and a pedestrian at 17 m in
    // front of a facade one block of cells instead of stripes of both. false: the
    // origin (or the viewpoint given).
    bool estimate_viewpoint = true;
    RingViewpointParams viewpoint_fit;
    // OK, or InvalidArgument naming the bad field (negative columns, non-finite
    // viewpoint, a bad viewpoint_fit).
    Status Validate() const;
  };
  // Beam ids above this are InvalidArgument: drivers publish the id as uint16.
  static constexpr int kMaxRingId = 65535;
  // More distinct rings among the usable points are InvalidArgument: the densest
  // lidars have 128 beams; ids running to thousands are not beam ids.
  static constexpr int kMaxRings = 1024;

  explicit RingOrganizer(const Params& params) : params_(params) {}

  // One row per ring id present among the usable points (finite, not (0,0,0); others
  // are dropped), rows by the ring's median elevation (atan2 from the viewpoint; ties
  // by ring id), so row 0 is the lowest; columns by rising azimuth (atan2(y, x)) from
  // the widest empty sector of the whole list. Each ring's points are given columns in
  // azimuth order, each as near its azimuth's column as the order allows (least
  // squares over the shifts): where points crowd (parallax, two returns of one firing)
  // they move to the next free cells of the row instead of sharing one, so with
  // automatic columns every usable point keeps a cell of its own. Pose is identity.
  // cell_of_point, when not null, receives for each point of the list its cell (-1
  // for unusable points; with too few columns a ring's crowded points share a cell
  // and the grid holds the nearest).
  // InvalidArgument when rings.size() != points.size(), a ring id is negative or above
  // kMaxRingId, more than kMaxRings rings, no point is usable, params are bad or the
  // grid would exceed ScanOrganizer::kMaxGridCells.
  Result<Scan> Organize(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& rings,
                        std::vector<int>* cell_of_point = nullptr) const;

 private:
  Params params_;
};

}  // namespace silhouette
