#include "tests/testing/scanner_fixtures.h"

#include <cmath>

namespace silhouette::testing {

SyntheticScanner::Params ExactScannerParams(int cols, int rows) {
  SyntheticScanner::Params p;
  p.points_per_line = cols;
  p.lines = rows;
  p.range_noise_sigma_m = 0.0;
  return p;
}

Eigen::Vector3d ExpectedRay(const SyntheticScanner::Params& p, int row, int col) {
  const double az = -0.5 * p.horizontal_fov.radians() +
                    p.horizontal_fov.radians() * col / (p.points_per_line - 1);
  const double el = p.min_elevation.radians() +
                    (p.max_elevation.radians() - p.min_elevation.radians()) * row / (p.lines - 1);
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}

}  // namespace silhouette::testing
