#include "silhouette/detect/segmenter.h"

#include <utility>

namespace silhouette {
namespace {

// "render.max_jump_m: ..." from a stage's "max_jump_m: ...".
Status Prefixed(const Status& s, const char* field) {
  return s.ok() ? s : Status(s.code(), std::string(field) + "." + s.message());
}

}  // namespace

Status Segmenter::Params::Validate() const {
  SILHOUETTE_RETURN_IF_ERROR(Prefixed(floor.Validate(), "floor"));
  SILHOUETTE_RETURN_IF_ERROR(Prefixed(render.Validate(), "render"));
  SILHOUETTE_RETURN_IF_ERROR(Prefixed(binarise.Validate(), "binarise"));
  SILHOUETTE_RETURN_IF_ERROR(Prefixed(contours.Validate(), "contours"));
  return Status::Ok();
}

Segmenter::Segmenter(const Params& params)
    : params_(params),
      labeller_(params.floor),
      renderer_(params.render),
      binariser_(params.binarise),
      extractor_(params.contours) {}

Result<LabelGrid> Segmenter::Label(const Scan& scan, StageTimes* times) const {
  SILHOUETTE_RETURN_IF_ERROR(Prefixed(params_.floor.Validate(), "floor"));
  ScopedStageTimer timer(times, kStageLabelling);
  return labeller_.Label(scan);
}

Result<ViewSegmentation> Segmenter::SegmentView(const Scan& scan, const LabelGrid& labels,
                                                const Eigen::Isometry3d& view_from_scanner,
                                                StageTimes* times) const {
  // Validated up front so a bad later stage costs no rendering.
  SILHOUETTE_RETURN_IF_ERROR(Prefixed(params_.render.Validate(), "render"));
  SILHOUETTE_RETURN_IF_ERROR(Prefixed(params_.binarise.Validate(), "binarise"));
  SILHOUETTE_RETURN_IF_ERROR(Prefixed(params_.contours.Validate(), "contours"));
  ViewSegmentation out;
  {
    ScopedStageTimer timer(times, kStageRendering);
    SILHOUETTE_ASSIGN_OR_RETURN(out.image, renderer_.Render(scan, labels, view_from_scanner));
  }
  cv::Mat1b thresholded;
  {
    ScopedStageTimer timer(times, kStageBinarisation);
    SILHOUETTE_ASSIGN_OR_RETURN(thresholded, binariser_.Threshold(out.image));
  }
  {
    ScopedStageTimer timer(times, kStageOpening);
    SILHOUETTE_ASSIGN_OR_RETURN(out.binary, binariser_.Open(thresholded));
  }
  {
    ScopedStageTimer timer(times, kStageContours);
    SILHOUETTE_ASSIGN_OR_RETURN(out.contours, extractor_.Extract(out.binary));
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
