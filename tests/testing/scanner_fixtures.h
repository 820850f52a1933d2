// Shared by the tests of the virtual scanner, analytic (tests/synth) and on meshes
// (tests/tools/sim): a noise-free scanner and its rays written out independently of
// SyntheticScanner, so ranges can be checked against closed-form distances.
#pragma once

#include <Eigen/Core>

#include "silhouette/synth/synthetic_scanner.h"

namespace silhouette::testing {

// Default scanner (sweep grid, 180 x 120 deg) with `cols` points per line, `rows`
// lines and no range noise (dropouts are off by default).
SyntheticScanner::Params ExactScannerParams(int cols = 181, int rows = 250);

// The unit ray of cell (row, col) of the sweep grid as synthetic_scanner.h defines it:
// azimuth from -fov/2 (column 0, right) to +fov/2, elevation from min (row 0) to max.
Eigen::Vector3d ExpectedRay(const SyntheticScanner::Params& p, int row, int col);

}  // namespace silhouette::testing
