// Annotated 3D boxes of a lidar sweep (Argoverse 2 style cuboids, as converted in
// lidar_argoverse2_sample/<timestamp>.json) and the indices of the sweep's points inside
// them: the ground truth for a pedestrian evaluation on a real sweep. Knows nothing of
// scans or grids: points are the sweep's list in file order (ReadKittiBinPoints), so the
// indices can be mapped to cells with RingOrganizer's cell_of_point. Free functions:
// thread-compatible.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "silhouette/core/result.h"

namespace silhouette::eval {

// A box in the points' frame: centred at `centre_m`, extents length (along its own x),
// width (y) and height (z), turned by `yaw_rad` about z (counter-clockwise from x).
struct Cuboid {
  std::string category;  // "PEDESTRIAN", "REGULAR_VEHICLE", ...
  std::string track;     // the object's track id across sweeps
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d size_lwh_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
};

// The "cuboids" array of a sweep's json (category, track_uuid, center_xyz_m,
// size_lwh_m, yaw_rad per entry; other keys ignored). NotFound when the file cannot be
// opened; InvalidArgument naming the file and the entry for malformed json, a missing
// or mistyped key, a non-finite value or a negative size.
Result<std::vector<Cuboid>> ReadSweepCuboids(const std::string& json_path);

// Indices (ascending) of the points inside `box`: |R(yaw)^T (p - centre)| <= size / 2 on
// every axis, boundary included (the rule the json's num_interior_pts was counted by).
// Non-finite points are never inside.
std::vector<int> PointsInCuboid(const std::vector<Eigen::Vector3f>& points, const Cuboid& box);

struct LabelledObject {
  Cuboid box;
  std::vector<int> points;  // PointsInCuboid
};
// Every cuboid of `category` (default: pedestrians) with its points, in the list's order.
std::vector<LabelledObject> ObjectsOfCategory(const std::vector<Eigen::Vector3f>& points,
                                              const std::vector<Cuboid>& cuboids,
                                              const std::string& category = "PEDESTRIAN");

}  // namespace silhouette::eval
