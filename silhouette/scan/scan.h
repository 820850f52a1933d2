// An organized 3D laser scan: a grid of points, columns = vertical sweeps (constant
// azimuth), rows = points along a sweep ordered by rising elevation (row 0 lowest).
// This is the AIS 3DLS layout of Stiene 2006 sec. 1.2 (e.g. 361 x 500). Points are in
// the scanner frame (REP-103: x forward, y left, z up, metres); `pose` places the
// scanner in the world and is used to level the scan and to pick virtual views.
// A plain value type: copyable, no invariants beyond those Validate() checks.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "silhouette/core/status.h"

namespace silhouette {

struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();

  // world_from_scanner
  Eigen::Isometry3d ToIsometry() const;
};

struct Scan {
  int width = 0;   // columns (sweeps)
  int height = 0;  // rows (points per sweep)
  // Row-major, index = row * width + col. Invalid cells hold NaN.
  std::vector<Eigen::Vector3f> points;
  // 1 where the scanner had a return; NaN/inf points are always invalid.
  std::vector<uint8_t> valid;
  Pose pose;

  int size() const { return width * height; }
  int Index(int row, int col) const { return row * width + col; }
  bool IsValid(int index) const { return valid[index] != 0; }
  int CountValid() const;

  // OK when width, height, points and valid agree, and every valid point is finite
  // and no farther than `max_range_m`. Messages name the field ("scan.width", ...).
  Status Validate(double max_range_m = 1000.0) const;
};

// Per-point class from the floor labeller (Stiene 2006 sec. 2) and the wall labeller
// (ours: large vertical planes). Kept as integers: never renumber.
enum class PointLabel : uint8_t { kInvalid = 0, kFloor = 1, kObject = 2, kCeiling = 3, kWall = 4 };

// One label per scan cell, same indexing as Scan::points.
using LabelGrid = std::vector<PointLabel>;

}  // namespace silhouette
