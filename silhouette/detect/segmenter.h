// The contour extraction cascade of Stiene 2006 Fig. 2: floor/ceiling labelling, range
// image rendering without interpolation across jumps, adaptive binarisation, opening,
// contour following. Four additions of ours: a scan without a pose (depth cameras,
// hand-held scanners) is levelled by its support plane before the labelling, walls are
// labelled after the floor and removed with it, the pixel sizes of binarisation and
// contour filtering follow the range image's resolution (which by default follows the
// sensor's), and the binarised regions are split where their surface breaks in depth
// before their contours are followed (split.enabled).
// Immutable: thread-safe.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <vector>

#include "silhouette/contours/binariser.h"
#include "silhouette/contours/contour.h"
#include "silhouette/contours/contour_extractor.h"
#include "silhouette/contours/depth_splitter.h"
#include "silhouette/core/result.h"
#include "silhouette/core/stage_timer.h"
#include "silhouette/floor/floor_labeller.h"
#include "silhouette/floor/support_plane.h"
#include "silhouette/floor/wall_labeller.h"
#include "silhouette/range_image/range_image_renderer.h"
#include "silhouette/scan/scan.h"

namespace silhouette {

// Stage names used in StageTimes (and so in RPC responses and benchmarks).
inline constexpr const char* kStageLabelling = "labelling";
inline constexpr const char* kStageRendering = "rendering";
inline constexpr const char* kStageBinarisation = "binarisation";
inline constexpr const char* kStageOpening = "opening";
inline constexpr const char* kStageSplitting = "splitting";
inline constexpr const char* kStageContours = "contours";
inline constexpr const char* kStageFeatures = "features";
inline constexpr const char* kStageClassification = "classification";

struct ViewSegmentation {
  RangeImage image;
  cv::Mat1b binary;  // after opening (before the depth split)
  std::vector<Contour> contours;
};

class Segmenter {
 public:
  struct Params {
    FloorLabeller::Params floor;
    // A scan without a pose (HasNoPose: identity, e.g. PCD's default VIEWPOINT) may be
    // tilted any way: it is levelled by its support plane (floor or table top) when one
    // is found, so that the plane is floor to the slope rule and what stands on it
    // object. A scan with a pose keeps the paper's levelling by it (floor.level_with_pose)
    // when its points bear it out (pose_check_tilt). Without a plane (NotFound) the scan
    // is labelled as it is, as the paper would. false: the paper's labelling throughout.
    bool level_by_support_plane = true;
    SupportPlaneFinder::Params support;
    // With level_by_support_plane and floor.level_with_pose, the support plane of a scan
    // with a pose is searched around the pose's up axis: the pose is kept (the paper's
    // levelling) when the plane is tilted by at most this in the posed frame. Otherwise
    // (none found, or tilted more) the pose's gravity is not borne out by the points
    // (e.g. a PCD VIEWPOINT that turns a camera cloud upside down for display) and the
    // scan is levelled as one without a pose, by the plane around the scanner's z axis
    // (or the one around the pose's up, if that is all there is); the pose stays when
    // neither exists. Ours: tau of the slope rule, since a support plane tilted more in
    // the posed frame is object to it anyway. 0: poses are always trusted (no search).
    Angle pose_check_tilt = Degrees(20);
    // In a scan levelled by its support plane, floor points more than this above the
    // plane become object (RejectFloorAboveSupport): the feet of walls and objects far
    // out, whose slope down to a neighbour metres nearer is flat. Ours: on the wild
    // heldout_dev scans (development data) 85-95 % of the false floor points lie more
    // than 5 cm above the plane and no true floor point more than 5 cm off it; 0.1 m
    // leaves room for uneven floors and 1 cm range noise. Infinity: off.
    double max_height_above_support_m = 0.1;
    // ... plus this much per metre from the scanner along the plane, so that ground
    // rising slowly away from the scanner (outdoors; a plane fitted to a floor that is
    // not quite one) stays floor. Ours: a 2 % grade, 0.2 m more at 10 m.
    double support_grade = 0.02;
    // After the floor labelling, in the same levelled frame: walls, large vertical
    // planes, become PointLabel::kWall, which render.remove_walls takes out of the range
    // image like the floor, so that what stands against a wall is a contour of its own
    // (wall_labeller.h; ours, measured in docs/EVALUATION_RANGE.md).
    WallLabeller::Params walls;
    RangeImageRenderer::Params render;
    // binarise and contours give their sizes in pixels at this many pixels per degree
    // (their defaults were chosen at 4); each range image scales them to its own
    // resolution (Binariser::Params::Scaled, ContourExtractor::Params::Scaled), so an
    // object gives the same silhouette at any. 0: the sizes are used as given.
    double reference_pixels_per_degree = 4.0;
    Binariser::Params binarise;
    // Between opening and contour following (ours, after Bogoslavskyi & Stachniss 2016):
    // each binarised region is cut where its surface breaks in depth, so that an object
    // touching a wall or furniture is a contour of its own (depth_splitter.h; off by
    // default, measured there).
    DepthSplitter::Params split;
    ContourExtractor::Params contours;
    Status Validate() const;
  };

  explicit Segmenter(const Params& params);

  // Labelling alone (done once per scan, shared by all views), including the support
  // plane search (for a scan without a pose, and to check a pose) and the walls (timed
  // as part of kStageLabelling).
  Result<LabelGrid> Label(const Scan& scan, StageTimes* times = nullptr) const;
  // Rendering to contours for one view; binarisation and contour filtering with their
  // pixel sizes scaled to the image's resolution. With split.enabled the depth split is
  // timed as kStageSplitting.
  Result<ViewSegmentation> SegmentView(const Scan& scan, const LabelGrid& labels,
                                       const Eigen::Isometry3d& view_from_scanner,
                                       StageTimes* times = nullptr) const;

  const Params& params() const { return params_; }

 private:
  // The floor labelling and the rotation it levelled the scan by.
  Result<LabelGrid> LabelFloor(const Scan& scan, Eigen::Quaterniond* levelled_from_scanner) const;

  Params params_;
  FloorLabeller labeller_;
  WallLabeller walls_;
  SupportPlaneFinder support_;
  RangeImageRenderer renderer_;
};

// The paper trains from three views per scan (sec. 5): the scanner's own and two
// virtual views moved sideways and up/down, looking the same way.
std::vector<Eigen::Isometry3d> DefaultTrainingViews();

}  // namespace silhouette
