// The ground-truth labels file `silhouette-sim scene --labels X.labels` writes beside a
// scan: plain text, ONE LINE PER CELL in the scan's row-major order (line i + 1 is cell
// i = row * width + col, the order of Scan::points in .pcd and .3d; for a lidar sweep
// written with a ring field, one line per point of the file, in its order), no header:
//
//   <kind> <instance> <class>
//
// kind: SurfaceKind as a number (0 none: no return or dropped, 1 floor, 2 ceiling,
// 3 wall, 4 object); instance: the object's instance id (0 when kind != 4); class: the
// object's class name ("person", "chair", ...), "-" when instance is 0. Class names
// contain no white space. Free functions: thread-compatible.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "silhouette/core/result.h"
#include "silhouette/synth/synthetic_scanner.h"

namespace silhouette::sim {

struct CellLabel {
  SurfaceKind kind = SurfaceKind::kNone;
  int32_t instance = 0;
  std::string class_name = "-";
};

// Writes the labels of `scan`. InvalidArgument when its ground truth does not match the
// grid or an instance id has no class; Internal when the file cannot be written.
Status WriteLabels(const SyntheticScan& scan, const std::string& path);
// The same for the points of a file that holds only some cells in its own order (a
// lidar sweep of WritePcdRings): line k + 1 is cell cells[k]. InvalidArgument also for a
// cell outside the grid.
Status WriteLabels(const SyntheticScan& scan, const std::vector<int>& cells,
                   const std::string& path);
// The valid cells of `scan` in WritePcdRings' point order (column by column, rows rising).
std::vector<int> RingFileCells(const Scan& scan);

// Reads a labels file. NotFound when it cannot be opened, DataLoss naming the line for
// a malformed one.
Result<std::vector<CellLabel>> ReadLabels(const std::string& path);

}  // namespace silhouette::sim
