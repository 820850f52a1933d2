// Small organized scans of analytic scenes for the segmentation tests: a spherical grid
// of rays (column = azimuth, row = elevation, row 0 lowest, as Scan requires) cast from
// the origin against planes and axis-aligned boxes, with exact labels and the surface
// each point lies on. Noise-free, so tests can predict every pixel.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "silhouette/scan/scan.h"

namespace silhouette::testing {

// The points p with normal . p = offset_m, hit by rays with direction . normal > 0.
struct FixturePlane {
  Eigen::Vector3d normal;
  double offset_m;
  PointLabel label;
};

struct FixtureBox {
  Eigen::Vector3d min_m;
  Eigen::Vector3d max_m;
};

struct FixtureScene {
  std::vector<FixturePlane> planes;
  std::vector<FixtureBox> boxes;
};

// A wall 6 m ahead (x = 6), the floor 1 m below the scanner (z = -1) and a box standing
// on it 3 m ahead: x in [3, 3.4], y in [-0.4, 0.4], z in [-1, 0.2].
FixtureScene WallFloorBoxScene();
// The same plus a second, smaller box standing at 4.5 m to the left (y in [1.2, 1.8]).
FixtureScene WallFloorTwoBoxesScene();

struct FixtureGrid {
  int width = 121;  // columns, azimuth rising with the column
  int height = 81;  // rows, elevation rising with the row
  double azimuth_first_deg = -30;
  double azimuth_last_deg = 30;
  double elevation_first_deg = -20;
  double elevation_last_deg = 20;
};

struct FixtureScan {
  Scan scan;
  LabelGrid labels;          // the plane's label, kObject on boxes, kInvalid on misses
  std::vector<int> surface;  // -1: miss; i < planes: planes[i]; else boxes[i - planes]
};

// Unit direction of azimuth/elevation (radians) in the scanner frame.
Eigen::Vector3d Direction(double azimuth_rad, double elevation_rad);

// Distance along `dir` (unit) from the origin to the first surface, and which one.
std::optional<std::pair<double, int>> CastRay(const FixtureScene& scene,
                                              const Eigen::Vector3d& origin,
                                              const Eigen::Vector3d& dir);

FixtureScan MakeFixtureScan(const FixtureScene& scene, const FixtureGrid& grid = {});

}  // namespace silhouette::testing
