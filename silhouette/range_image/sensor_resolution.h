// The angular resolution of an organized scan's sensor, read from its grid: the median
// angle (seen from the scanner) between the points of horizontally and of vertically
// adjacent valid cells. A Kinect's 640 x 480 frame gives ~0.1 deg both ways; a tilting
// line scanner as the 3DLS of Stiene 2006 sec. 1.2 at 361 x 500, 0.5 deg between beams
// and 0.17 deg between tilt steps (0.24 deg straight ahead, less towards the tilt axis
// at the sides).
// Plain function of a value: thread-safe.
#pragma once

#include "silhouette/scan/scan.h"

namespace silhouette {

struct AngularSteps {
  double horizontal_rad = 0;  // median over adjacent cells of a row; 0: too few pairs
  double vertical_rad = 0;    // median over adjacent cells of a column; 0: too few pairs
  int horizontal_pairs = 0;   // pairs the medians were taken over
  int vertical_pairs = 0;
  // The side of a square holding one cell's solid angle: the geometric mean of the two
  // medians (the one with enough pairs, >= kMinPairs, when only one has), else 0.
  double cell_side_rad() const;
  static constexpr int kMinPairs = 16;
};

// Samples about `max_pairs` cells per direction on a regular lattice (cost independent
// of the scan size); pairs of coinciding directions (duplicated cells) and pairs with a
// non-finite point are skipped.
AngularSteps MedianAngularSteps(const Scan& scan, int max_pairs = 4096);

}  // namespace silhouette
