#include "silhouette/detect/segmenter.h"

#include <cmath>
#include <numbers>
#include <string>
#include <utility>

namespace silhouette {
namespace {

// "render.max_jump_m: ..." from a stage's "max_jump_m: ...".
Status Prefixed(const Status& s, const char* field) {
  return s.ok() ? s : Status(s.code(), std::string(field) + "." + s.message());
}

Status CheckReference(double reference_pixels_per_degree) {
  if (std::isfinite(reference_pixels_per_degree) && reference_pixels_per_degree >= 0) {
    return Status::Ok();
  }
  return Status::InvalidArgument(
      "reference_pixels_per_degree: must be finite and >= 0 (0: sizes as given), got " +
      std::to_string(reference_pixels_per_degree));
}

// The support-plane fields of Segmenter::Params.
Status CheckSupportParams(const Segmenter::Params& p) {
  SILHOUETTE_RETURN_IF_ERROR(Prefixed(p.support.Validate(), "support"));
  const double tilt = p.pose_check_tilt.radians();
  if (!(tilt >= 0 && tilt < std::numbers::pi / 2)) {
    return Status::InvalidArgument("pose_check_tilt: must lie in [0, 90) deg (0: off), got " +
                                   std::to_string(p.pose_check_tilt.degrees()) + " deg");
  }
  if (!(p.support_grade >= 0 && std::isfinite(p.support_grade))) {
    return Status::InvalidArgument("support_grade: must be finite and >= 0, got " +
                                   std::to_string(p.support_grade));
  }
  if (!(p.max_height_above_support_m >= 0)) {
    return Status::InvalidArgument(
        "max_height_above_support_m: must be >= 0 (infinity: off), got " +
        std::to_string(p.max_height_above_support_m));
  }
  return Status::Ok();
}

}  // namespace

Status Segmenter::Params::Validate() const {
  SILHOUETTE_RETURN_IF_ERROR(Prefixed(floor.Validate(), "floor"));
  SILHOUETTE_RETURN_IF_ERROR(Prefixed(walls.Validate(), "walls"));
  if (level_by_support_plane) SILHOUETTE_RETURN_IF_ERROR(CheckSupportParams(*this));
  SILHOUETTE_RETURN_IF_ERROR(Prefixed(render.Validate(), "render"));
  SILHOUETTE_RETURN_IF_ERROR(CheckReference(reference_pixels_per_degree));
  SILHOUETTE_RETURN_IF_ERROR(Prefixed(binarise.Validate(), "binarise"));
  SILHOUETTE_RETURN_IF_ERROR(Prefixed(split.Validate(), "split"));
  SILHOUETTE_RETURN_IF_ERROR(Prefixed(contours.Validate(), "contours"));
  return Status::Ok();
}

Segmenter::Segmenter(const Params& params)
    : params_(params),
      labeller_(params.floor),
      walls_(params.walls),
      support_(params.support),
      renderer_(params.render) {}

Result<LabelGrid> Segmenter::Label(const Scan& scan, StageTimes* times) const {
  SILHOUETTE_RETURN_IF_ERROR(Prefixed(params_.floor.Validate(), "floor"));
  SILHOUETTE_RETURN_IF_ERROR(Prefixed(params_.walls.Validate(), "walls"));
  ScopedStageTimer timer(times, kStageLabelling);
  Eigen::Quaterniond levelled_from_scanner = Eigen::Quaterniond::Identity();
  SILHOUETTE_ASSIGN_OR_RETURN(LabelGrid labels, LabelFloor(scan, &levelled_from_scanner));
  if (params_.walls.enabled) {
    const Eigen::Vector3f up =
        (levelled_from_scanner.normalized().inverse() * Eigen::Vector3d::UnitZ()).cast<float>();
    SILHOUETTE_RETURN_IF_ERROR(walls_.Label(scan, up, labels).status());
  }
  return labels;
}

Result<LabelGrid> Segmenter::LabelFloor(const Scan& scan,
                                        Eigen::Quaterniond* levelled_from_scanner) const {
  // The levelling of FloorLabeller::Label(scan): by the pose when it asks for it.
  const Eigen::Quaterniond& q = scan.pose.orientation;
  const bool bad_pose = !q.coeffs().allFinite() || q.norm() < 1e-6;  // the labeller words it
  if (params_.floor.level_with_pose && !bad_pose) *levelled_from_scanner = q.normalized();
  if (!params_.level_by_support_plane) return labeller_.Label(scan);
  SILHOUETTE_RETURN_IF_ERROR(CheckSupportParams(params_));
  // A pose is kept (the paper's levelling) when the support plane searched around its up
  // axis is tilted by at most pose_check_tilt in the posed frame. Otherwise, and without
  // a pose, the plane searched around the scanner's own z axis levels the scan (or, with
  // a pose and none there, the plane found around the pose's up).
  const bool posed = !HasNoPose(scan);
  if (posed &&
      (bad_pose || !params_.floor.level_with_pose || params_.pose_check_tilt.radians() == 0)) {
    return labeller_.Label(scan);
  }
  Result<SupportPlane> around_pose = Status::NotFound("no pose");
  if (posed) {
    around_pose = support_.Find(scan, q.normalized().inverse() * Eigen::Vector3d::UnitZ());
    if (around_pose.ok() && around_pose->tilt_rad <= params_.pose_check_tilt.radians()) {
      return labeller_.Label(scan);
    }
    if (!around_pose.ok() && around_pose.status().code() != StatusCode::kNotFound) {
      return around_pose.status();
    }
  }
  Result<SupportPlane> plane = support_.Find(scan);
  if (!plane.ok() && plane.status().code() != StatusCode::kNotFound) return plane.status();
  if (!plane.ok()) plane = std::move(around_pose);
  if (plane.ok()) {
    *levelled_from_scanner = plane->LevelledFromScanner();
    SILHOUETTE_ASSIGN_OR_RETURN(LabelGrid labels, labeller_.Label(scan, *levelled_from_scanner));
    if (std::isfinite(params_.max_height_above_support_m)) {
      RejectFloorAboveSupport(scan, *plane, params_.max_height_above_support_m,
                              params_.support_grade, labels);
    }
    return labels;
  }
  return labeller_.Label(scan);
}

Result<ViewSegmentation> Segmenter::SegmentView(const Scan& scan, const LabelGrid& labels,
                                                const Eigen::Isometry3d& view_from_scanner,
                                                StageTimes* times) const {
  // Validated up front so a bad later stage costs no rendering.
  SILHOUETTE_RETURN_IF_ERROR(Prefixed(params_.render.Validate(), "render"));
  SILHOUETTE_RETURN_IF_ERROR(Prefixed(params_.binarise.Validate(), "binarise"));
  SILHOUETTE_RETURN_IF_ERROR(Prefixed(params_.split.Validate(), "split"));
  SILHOUETTE_RETURN_IF_ERROR(Prefixed(params_.contours.Validate(), "contours"));
  SILHOUETTE_RETURN_IF_ERROR(CheckReference(params_.reference_pixels_per_degree));
  ViewSegmentation out;
  {
    ScopedStageTimer timer(times, kStageRendering);
    SILHOUETTE_ASSIGN_OR_RETURN(out.image, renderer_.Render(scan, labels, view_from_scanner));
  }
  // The pixel sizes at this image's resolution (cheap: the stages are their Params).
  const double reference = params_.reference_pixels_per_degree;
  const double pixels_per_degree = std::numbers::pi / 180.0 / out.image.projection.rad_per_px;
  const double factor = reference > 0 ? pixels_per_degree / reference : 1.0;
  const Binariser binariser(params_.binarise.Scaled(factor));
  const ContourExtractor extractor(params_.contours.Scaled(factor));
  cv::Mat1b thresholded;
  {
    ScopedStageTimer timer(times, kStageBinarisation);
    SILHOUETTE_ASSIGN_OR_RETURN(thresholded, binariser.Threshold(out.image));
  }
  {
    ScopedStageTimer timer(times, kStageOpening);
    SILHOUETTE_ASSIGN_OR_RETURN(out.binary, binariser.Open(thresholded));
  }
  // The depth split as configured, or because the image is drawn finely enough.
  DepthSplitter::Params split = params_.split;
  split.enabled = split.EnabledAt(pixels_per_degree);
  if (!split.enabled) {
    ScopedStageTimer timer(times, kStageContours);
    SILHOUETTE_ASSIGN_OR_RETURN(out.contours, extractor.Extract(out.binary));
    return out;
  }
  RegionParts parts;
  {
    ScopedStageTimer timer(times, kStageSplitting);
    SILHOUETTE_ASSIGN_OR_RETURN(parts, DepthSplitter(split).Split(out.image, out.binary));
  }
  {
    ScopedStageTimer timer(times, kStageContours);
    SILHOUETTE_ASSIGN_OR_RETURN(out.contours, extractor.ExtractParts(parts));
  }
  return out;
}

// The paper renders three views per training scan (sec. 5) without giving their poses.
// Ours: the scanner's own, and two cameras displaced diagonally to either side of it,
// 0.5 m sideways and 0.2 m in height, looking the same way: far enough to change
// the silhouettes' outline and perspective, near enough to see the same objects.
// A camera at c (scanner frame) with the scanner's orientation maps p to p - c.
std::vector<Eigen::Isometry3d> DefaultTrainingViews() {
  const auto camera_at = [](double y, double z) {
    Eigen::Isometry3d view_from_scanner = Eigen::Isometry3d::Identity();
    view_from_scanner.translation() = -Eigen::Vector3d(0.0, y, z);
    return view_from_scanner;
  };
  return {Eigen::Isometry3d::Identity(), camera_at(0.5, 0.2), camera_at(-0.5, -0.2)};
}

}  // namespace silhouette
