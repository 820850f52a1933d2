// The range pipeline's segmentation on real scans: every stage of the cascade
// (floor/ceiling labelling, range image, adaptive threshold, opening, contours) from one
// scan file, as a picture and a table row, for docs/EVALUATION_REAL_SCANS.md.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "silhouette/core/result.h"
#include "silhouette/core/stage_timer.h"
#include "silhouette/detect/segmenter.h"

namespace silhouette::eval {

struct RealScanSegmentation {
  std::string name;  // file name
  int width = 0, height = 0;
  int valid_points = 0;
  int floor_points = 0, ceiling_points = 0, wall_points = 0, object_points = 0;
  cv::Size image_size;
  int contours = 0;
  StageTimes times;
  // Four panels, top to bottom: the scan's own grid coloured by label (floor green,
  // ceiling blue, walls orange, objects gray by range; the range image leaves those out,
  // so this is where the labelling shows), the range image, the binary image after
  // opening, and the contours (one colour each) over the range image.
  cv::Mat3b picture;
};

// Reads `path` (ReadScanFile; camera-style clouds, z forward, need `optical_frame`, as
// the client's --optical-frame) and segments its scanner's own view with `params`.
// Errors of the reader or the pipeline, prefixed with the file name.
Result<RealScanSegmentation> SegmentRealScan(const std::string& path,
                                             const Segmenter::Params& params,
                                             bool optical_frame = false);

// The markdown table of the rows (one per scan).
std::string SegmentationTable(const std::vector<RealScanSegmentation>& rows);

}  // namespace silhouette::eval
