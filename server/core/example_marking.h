// How a client marks the objects of a training scan, and the instance of each scan cell
// that a marking gives (ExampleLabeller's input: 0 background, k instance k). Resolved
// in the service core, not in a front end: a mask needs the segmenter's range image, a
// box is geometry, and the refusals should be one set whatever front end sent them
// (../shared/STYLE.md sec. 6). A front end copies what the client sent into a Marking.
// Pure functions: thread-safe.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <variant>
#include <vector>

#include "silhouette/core/result.h"
#include "silhouette/detect/segmenter.h"
#include "silhouette/scan/scan.h"

namespace silhouette {

// The points inside an axis-aligned box (scanner frame); min below max on every axis.
struct MarkedBox {
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_m = Eigen::Vector3d::Zero();
};

// One object: the points at these indices (at least one).
struct MarkedIndices {
  std::vector<int64_t> indices;
};

// Several objects: instance k + 1 is the points of instances[k] (1 to 255 lists, none
// empty, no point in two).
struct MarkedInstances {
  std::vector<std::vector<int64_t>> instances;
};

// One label per point: 0 background, k (at most 255) instance k.
struct MarkedLabels {
  std::vector<uint32_t> labels;
};

// The nonzero pixels of a mask over the scanner's own range image (view identity,
// rendered by the segmenter), which must have that image's size.
struct MarkedMask {
  cv::Mat1b mask;
};

// std::monostate: the scan is not marked (refused).
using Marking = std::variant<std::monostate, MarkedBox, MarkedIndices, MarkedInstances,
                             MarkedLabels, MarkedMask>;

// The instance of each cell of `scan` under `marking`. Indices and labels count the
// points as the client numbered them (its cloud as sent): `cell_of_point[i]` is point
// i's cell in `scan`, -1 for a point the scan holds no cell for (no return, organized
// by ring), which marks nothing; empty: point i is cell i.
// InvalidArgument naming `field` and the marking as the AddExamples message does
// (`field` "examples[2].scan": "examples[2].scan.box: ...", ".indices", ".instances[k]",
// ".labels[i]", ".mask"; "examples[2].scan: ..." when unmarked).
Result<std::vector<uint8_t>> MarkCells(const Scan& scan, const std::vector<int>& cell_of_point,
                                       const Marking& marking, const Segmenter& segmenter,
                                       const std::string& field);

}  // namespace silhouette
