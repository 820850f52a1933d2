// The contour extraction cascade of Stiene 2006 Fig. 2: floor/ceiling labelling, range
// image rendering without interpolation across jumps, adaptive binarisation, opening,
// contour following. Immutable: thread-safe.
#pragma once

#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "silhouette/contours/binariser.h"
#include "silhouette/contours/contour.h"
#include "silhouette/contours/contour_extractor.h"
#include "silhouette/core/result.h"
#include "silhouette/core/stage_timer.h"
#include "silhouette/floor/floor_labeller.h"
#include "silhouette/range_image/range_image_renderer.h"
#include "silhouette/scan/scan.h"

namespace silhouette {

// Stage names used in StageTimes (and so in RPC responses and benchmarks).
inline constexpr const char* kStageLabelling = "labelling";
inline constexpr const char* kStageRendering = "rendering";
inline constexpr const char* kStageBinarisation = "binarisation";
inline constexpr const char* kStageOpening = "opening";
inline constexpr const char* kStageContours = "contours";
inline constexpr const char* kStageFeatures = "features";
inline constexpr const char* kStageClassification = "classification";

struct ViewSegmentation {
  RangeImage image;
  cv::Mat1b binary;  // after opening
  std::vector<Contour> contours;
};

class Segmenter {
 public:
  struct Params {
    FloorLabeller::Params floor;
    RangeImageRenderer::Params render;
    Binariser::Params binarise;
    ContourExtractor::Params contours;
    Status Validate() const;
  };

  explicit Segmenter(const Params& params);

  // Labelling alone (done once per scan, shared by all views).
  Result<LabelGrid> Label(const Scan& scan, StageTimes* times = nullptr) const;
  // Rendering to contours for one view.
  Result<ViewSegmentation> SegmentView(const Scan& scan, const LabelGrid& labels,
                                       const Eigen::Isometry3d& view_from_scanner,
                                       StageTimes* times = nullptr) const;

  const Params& params() const { return params_; }

 private:
  Params params_;
  FloorLabeller labeller_;
  RangeImageRenderer renderer_;
  Binariser binariser_;
  ContourExtractor extractor_;
};

// The paper trains from three views per scan (sec. 5): the scanner's own and two
// virtual views moved sideways and up/down, looking the same way.
std::vector<Eigen::Isometry3d> DefaultTrainingViews();

}  // namespace silhouette
