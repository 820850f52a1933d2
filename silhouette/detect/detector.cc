#include "silhouette/detect/detector.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "silhouette/classify/combination.h"
#include "silhouette/core/stage_timer.h"

namespace silhouette {

Status Detector::Params::Validate() const {
  SILHOUETTE_RETURN_IF_ERROR(segment.Validate());
  Status c = candidates.Validate();
  if (!c.ok()) return Status(c.code(), "candidates." + c.message());
  return descriptors.Validate();
}

Status Detector::Options::Validate() const {
  if (views.empty()) return Status::InvalidArgument("views: at least one view is needed");
  for (size_t i = 0; i < views.size(); ++i) {
    if (!views[i].matrix().allFinite()) {
      return Status::InvalidArgument("views[" + std::to_string(i) + "]: not finite");
    }
  }
  if (!std::isfinite(min_margin)) return Status::InvalidArgument("min_margin: must be finite");
  return Status::Ok();
}

Detector::Detector(const Params& params)
    : valid_(params.Validate()),
      segmenter_(params.segment),
      candidates_(params.candidates),
      descriptors_(params.descriptors) {}

Result<Recognition> Detector::Run(const Scan& scan,
                                  const std::vector<std::shared_ptr<const ClassModel>>& models,
                                  const Options& options, const CancelCheck& cancel) const {
  SILHOUETTE_RETURN_IF_ERROR(valid_);
  SILHOUETTE_RETURN_IF_ERROR(options.Validate());
  auto check = [&]() { return cancel ? cancel() : Status::Ok(); };

  // Which raw features are needed at all: computed once per candidate, shared by classes.
  std::set<DescriptorKind> needed;
  for (const auto& model : models) {
    for (const DescriptorModel* d : UsedDescriptors(*model, options.descriptors_to_use)) {
      needed.insert(d->kind);
    }
  }

  Recognition out;
  SILHOUETTE_ASSIGN_OR_RETURN(LabelGrid labels, segmenter_.Label(scan, &out.times));
  for (size_t v = 0; v < options.views.size(); ++v) {
    SILHOUETTE_RETURN_IF_ERROR(check());
    SILHOUETTE_ASSIGN_OR_RETURN(ViewSegmentation view,
                                segmenter_.SegmentView(scan, labels, options.views[v], &out.times));
    SILHOUETTE_RETURN_IF_ERROR(check());
    out.contours_considered += static_cast<int>(view.contours.size());
    ViewCandidates candidates;
    {
      ScopedStageTimer timer(&out.times, kStageCandidates);
      SILHOUETTE_ASSIGN_OR_RETURN(candidates, candidates_.Generate(scan, view));
    }
    out.candidates_considered += static_cast<int>(candidates.candidates.size());
    struct Decided {
      size_t candidate;
      ClassDecision decision;
    };
    std::vector<Decided> decided;
    for (size_t c = 0; c < candidates.candidates.size() && !needed.empty(); ++c) {
      ContourFeatures raw;
      {
        ScopedStageTimer timer(&out.times, kStageFeatures);
        const std::vector<cv::Point2f> points = ToFloatPoints(candidates.candidates[c].contour);
        for (DescriptorKind kind : needed) {
          Result<FeatureVector> f = descriptors_.Compute(kind, points);
          // A degenerate contour has no feature: it cannot be any class.
          if (f.ok()) raw.emplace(kind, std::move(f).value());
        }
      }
      ScopedStageTimer timer(&out.times, kStageClassification);
      const std::optional<ClassDecision> decision =
          BestClass(models, options.descriptors_to_use, raw, options.min_margin);
      if (decision) decided.push_back({c, *decision});
    }
    // Non-maximum suppression: of candidates sharing a part (a union and its parts, two
    // unions of one object), the one with the highest margin is the object.
    std::stable_sort(decided.begin(), decided.end(), [](const Decided& a, const Decided& b) {
      return a.decision.vote.margin() > b.decision.vote.margin();
    });
    std::vector<uint8_t> taken(view.contours.size(), 0);
    for (const Decided& k : decided) {
      const Candidate& candidate = candidates.candidates[k.candidate];
      if (std::any_of(candidate.parts.begin(), candidate.parts.end(),
                      [&](int p) { return taken[p] != 0; })) {
        continue;
      }
      for (int p : candidate.parts) taken[p] = 1;
      const ClassModel* best = k.decision.model;
      Detection d;
      d.class_name = best->class_name;
      d.class_id = best->class_id;
      d.model_version = best->version;
      d.score = k.decision.vote.score;
      d.threshold = k.decision.vote.threshold;
      d.view_index = static_cast<int>(v);
      d.contour_index = candidate.parts.front();
      d.parts = candidate.parts;
      d.contour = candidate.contour;
      const PointsSummary points =
          SummarisePartPoints(scan, view.image, candidates.region_of_pixel, candidate);
      d.centroid_m = points.centroid_m;
      d.extent_m = points.extent_m;
      d.num_points = points.num_points;
      out.detections.push_back(std::move(d));
    }
    out.views.push_back(std::move(view));
  }
  std::stable_sort(out.detections.begin(), out.detections.end(),
                   [](const Detection& a, const Detection& b) {
                     return a.score - a.threshold > b.score - b.threshold;
                   });
  return out;
}

}  // namespace silhouette
