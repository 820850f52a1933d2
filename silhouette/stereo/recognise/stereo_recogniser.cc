#include "silhouette/stereo/recognise/stereo_recogniser.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "silhouette/core/statistics.h"

namespace silhouette {
namespace {

bool InUnitRange(double v) { return std::isfinite(v) && v >= 0 && v <= 1; }

// The vertical shift (px) of the right image against the left, by phase correlation of
// the grey images at half size: the whole scene's, where one object's silhouettes may
// disagree because the colours found different things in the two views.
double VerticalShift(const StereoPair& pair) {
  cv::Mat left, right;
  cv::cvtColor(pair.left, left, cv::COLOR_BGR2GRAY);
  cv::cvtColor(pair.right, right, cv::COLOR_BGR2GRAY);
  cv::resize(left, left, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
  cv::resize(right, right, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
  left.convertTo(left, CV_64F);
  right.convertTo(right, CV_64F);
  cv::Mat window;
  cv::createHanningWindow(window, left.size(), CV_64F);
  return 2.0 * cv::phaseCorrelate(left, right, window).y;
}

}  // namespace

const char* StereoRuleName(StereoRule rule) {
  switch (rule) {
    case StereoRule::kThesis:
      return "thesis";
    case StereoRule::kFused:
      return "fused";
  }
  return "unknown";
}

Status StereoRecogniser::Params::Validate() const {
  SILHOUETTE_RETURN_IF_ERROR(measurer.Validate());
  SILHOUETTE_RETURN_IF_ERROR(descriptors.Validate());
  if (Status st = disparity.Validate(); !st.ok()) {
    return Status(st.code(), "stereo.disparity." + st.message());
  }
  if (Status st = background_cut.Validate(); !st.ok()) {
    return Status(st.code(), "stereo.background_cut." + st.message());
  }
  if (Status st = relief.Validate(); !st.ok()) {
    return Status(st.code(), "stereo.relief." + st.message());
  }
  if (rule != StereoRule::kThesis && rule != StereoRule::kFused) {
    return Status::InvalidArgument("stereo.rule: unknown value " +
                                   std::to_string(static_cast<int>(rule)));
  }
  if (!(max_error_p > 0 && max_error_p <= 100)) {
    return Status::InvalidArgument("stereo.max_error_p: must be in (0, 100]");
  }
  if (!(max_error_p_fused > 0 && max_error_p_fused <= 100)) {
    return Status::InvalidArgument("stereo.max_error_p_fused: must be in (0, 100]");
  }
  if (!(error_p_scale > 0) || !std::isfinite(error_p_scale)) {
    return Status::InvalidArgument("stereo.error_p_scale: must be positive");
  }
  if (!InUnitRange(weight_scale) || !InUnitRange(weight_colour) || !InUnitRange(weight_shape) ||
      weight_scale + weight_colour + weight_shape <= 0) {
    return Status::InvalidArgument("stereo.weight_*: each in [0, 1], not all 0");
  }
  if (!InUnitRange(min_score)) return Status::InvalidArgument("stereo.min_score: not in [0, 1]");
  if (other_regions < 0 || other_regions > 16) {
    return Status::InvalidArgument("stereo.other_regions: must be in [0, 16], got " +
                                   std::to_string(other_regions));
  }
  if (!InUnitRange(other_region_min_score)) {
    return Status::InvalidArgument("stereo.other_region_min_score: not in [0, 1]");
  }
  if (prefilter_shrink < 1 || prefilter_shrink > 16) {
    return Status::InvalidArgument("stereo.prefilter_shrink: must be in [1, 16]");
  }
  if (weight_shape > 0 && shape_descriptors.empty()) {
    return Status::InvalidArgument("stereo.shape_descriptors: empty while weight_shape > 0");
  }
  const std::vector<DescriptorKind> known = AllDescriptors();
  for (DescriptorKind k : shape_descriptors) {
    if (std::find(known.begin(), known.end(), k) == known.end()) {
      return Status::InvalidArgument("stereo.shape_descriptors: unknown descriptor " +
                                     std::to_string(static_cast<int>(k)));
    }
  }
  return Status::Ok();
}

namespace {
// The pre-filter's segmenter: the measurement's, with a quarter of its smallest object and
// no median. The shrunk image samples one pixel in every block (see Recognise), so a part
// a few pixels wide (a desk's edge 8 m away) is a line of single samples, which a median
// would erase; a pre-filter must not miss what the measurement would find.
ColourSegmenter::Params PrefilterParams(ColourSegmenter::Params p) {
  p.min_object_fraction /= 4;
  p.median_blur_px = 1;
  return p;
}
}  // namespace

StereoRecogniser::StereoRecogniser(const Params& params)
    : params_(params),
      measurer_(params.measurer),
      prefilter_(PrefilterParams(params.measurer.segmenter)),
      descriptors_(params.descriptors) {}

ContourFeatures StereoRecogniser::ShapeFeatures(const std::vector<cv::Point>& outline) const {
  std::vector<cv::Point2f> points(outline.begin(), outline.end());
  ContourFeatures out;
  for (DescriptorKind kind : params_.shape_descriptors) {
    Result<FeatureVector> f = descriptors_.Compute(kind, points);
    if (f.ok()) out.emplace(kind, std::move(f).value());
  }
  return out;
}

double StereoRecogniser::ShapeSimilarity(const ContourFeatures& features,
                                         const StereoClassModel& model) const {
  double sum = 0;
  for (DescriptorKind kind : params_.shape_descriptors) {
    auto it = features.find(kind);
    if (it == features.end()) continue;  // degenerate outline: this kind agrees 0
    double best = 0;
    for (const ContourFeatures& shape : model.shapes) {
      auto other = shape.find(kind);
      if (other == shape.end() || other->second.size() != it->second.size()) continue;
      const double norms = it->second.norm() + other->second.norm();
      if (!(norms > 0)) continue;
      best = std::max(best, 1.0 - (it->second - other->second).norm() / norms);
    }
    sum += best;
  }
  return params_.shape_descriptors.empty() ? 0 : sum / params_.shape_descriptors.size();
}

double StereoRecogniser::FusedScore(const Params& p, double error_p, double colour_similarity,
                                    double shape_similarity) {
  const double total = p.weight_scale + p.weight_colour + p.weight_shape;
  return (p.weight_scale * std::exp(-error_p / p.error_p_scale) +
          p.weight_colour * colour_similarity + p.weight_shape * shape_similarity) /
         total;
}

bool StereoRecogniser::FusedAccepted(const Params& p, double score, double error_p) {
  return score >= p.min_score && error_p <= p.max_error_p_fused;
}

Result<StereoClassModel> StereoRecogniser::Prepare(const StereoSignature& signature) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  if (signature.examples.empty()) {
    return Status::InvalidArgument("class '" + signature.class_name + "': no stereo example");
  }
  StereoClassModel model;
  model.class_id = signature.class_id;
  model.class_name = signature.class_name;
  model.colour = signature.examples.front().colour;
  std::vector<double> scales, silhouette_scales, region_scales;
  for (size_t i = 0; i < signature.examples.size(); ++i) {
    const StereoExample& e = signature.examples[i];
    const std::string field =
        "class '" + signature.class_name + "' example " + std::to_string(i) + ": ";
    for (double v : {e.scale_m, e.silhouette_scale_m, e.region_silhouette_scale_m}) {
      if (!(v >= 0) || !std::isfinite(v)) {
        return Status::InvalidArgument(field + "scales must be finite and >= 0");
      }
    }
    if (e.scale_m == 0 && e.silhouette_scale_m == 0) {
      return Status::InvalidArgument(field + "neither scale_m nor silhouette_scale_m is set");
    }
    if (e.scale_m > 0) scales.push_back(e.scale_m);
    if (e.silhouette_scale_m > 0) silhouette_scales.push_back(e.silhouette_scale_m);
    if (e.region_silhouette_scale_m > 0) region_scales.push_back(e.region_silhouette_scale_m);
    ContourFeatures shape = ShapeFeatures(e.boundary);
    if (!shape.empty()) model.shapes.push_back(std::move(shape));
  }
  // The median: one badly matched training pair does not move trainD.
  model.train_scale_m = Median(scales);
  model.train_silhouette_scale_m = Median(silhouette_scales);
  model.train_region_silhouette_scale_m = Median(region_scales);
  return model;
}

bool StereoRecogniser::LeakSuspected(const StereoClassModel& model,
                                     const StereoCandidate& c) const {
  // Not accepted, and measured larger than trained: by any amount, since a joined patch
  // of wall or occluder also pulls the colours down, and a region 1.6x its size (errorP
  // 23) was refused for its colours alone (development 88.2 % -> 89.1 %, no pair lost;
  // beyond errorP max_error_p_fused only: 88.2 %). A region whose own colours could not
  // make it accepted (a wall in a shade off the class's colours pulled them down) is cut
  // too, but must then score other_region_min_score (CutBackgroundAndRescore): at
  // min_score alone, on heldout_dev a dark grey class took a grey table top cut out of
  // its region, a wrong class and an answer where none was right
  // (docs/EVALUATION_STEREO.md).
  return model.train_silhouette_scale_m > 0 && !c.accepted &&
         c.silhouette_scale_m >
             std::max(model.train_silhouette_scale_m, model.train_region_silhouette_scale_m);
}

double StereoRecogniser::CutScoreBound(double colour_similarity) const {
  return FusedScore(params_, 0, colour_similarity, 1);
}

Result<const SceneDisparity*> StereoRecogniser::DisparityOver(const StereoPair& pair,
                                                              const StereoPairPrep& prep,
                                                              const cv::Rect& region,
                                                              DisparityCache* cache) const {
  for (const auto& [covered, d] : *cache) {
    if ((region & covered) == region) return &d;
  }
  SILHOUETTE_ASSIGN_OR_RETURN(
      SceneDisparity d,
      ComputeSceneDisparity(pair.left, pair.right, prep.left_sigma, params_.disparity, region));
  cache->emplace_back(region, std::move(d));
  return &cache->back().second;
}

Status StereoRecogniser::CutBackgroundAndRescore(const StereoPair& pair, const StereoPairPrep& prep,
                                                 const StereoClassModel& model, StereoCandidate* c,
                                                 StereoMeasurement* m, DisparityCache* disparities,
                                                 StageTimes* times) const {
  ScopedStageTimer timer(times, "background_cut");
  // Where the region lies, over the box its relief needs: the answer's relief, when it is
  // this region or its cut, takes the same map.
  SILHOUETTE_ASSIGN_OR_RETURN(
      const SceneDisparity* d,
      DisparityOver(pair, prep, ReliefBox(m->left.mask, params_.disparity.shrink, params_.relief),
                    disparities));
  SILHOUETTE_ASSIGN_OR_RETURN(const BackgroundCut left,
                              CutBackground(m->left.mask, *d, params_.background_cut));
  if (left.planes == 0 || cv::countNonZero(left.mask) == 0) return Status::Ok();
  // Two masks cut apart independently disagree at the corners the cut rounds, and the
  // silhouette scale takes their disagreement for depth: the cut region is measured as a
  // marked object is. Its colours are those of its own pixels: the wall or floor it was
  // cut from is in a shade of the object's colours, and its pixels pulled the region's
  // colours off them. Its stages count under background_cut alone.
  StereoCandidate with_cut;
  with_cut.model = c->model;
  SILHOUETTE_ASSIGN_OR_RETURN(std::optional<StereoMeasurement> cut,
                              MeasureFoundRegion(pair, prep, model, left.mask, &with_cut, times));
  // Not seen in the right view, or nothing measurable left: the region stands.
  if (!cut) return Status::Ok();
  // A region whose colours could not have made it accepted is a new hypothesis, as a
  // smaller region of the colours is: it must be as convincing (see LeakSuspected).
  if (CutScoreBound(c->colour_similarity) < params_.min_score &&
      !(with_cut.accepted && with_cut.score >= params_.other_region_min_score)) {
    return Status::Ok();
  }
  if (with_cut.measured && with_cut.score > c->score) {
    with_cut.background_cut = true;
    *c = std::move(with_cut);
    *m = std::move(*cut);
  }
  return Status::Ok();
}

Result<std::optional<StereoMeasurement>> StereoRecogniser::MeasureFoundRegion(
    const StereoPair& pair, const StereoPairPrep& prep, const StereoClassModel& model,
    const cv::Mat& left_mask, StereoCandidate* scored, StageTimes* times) const {
  Result<StereoMeasurement> m = measurer_.MeasureMarked(pair, model.colour, left_mask);
  if (!m.ok()) return std::optional<StereoMeasurement>();
  SILHOUETTE_RETURN_IF_ERROR(measurer_.DescribeColours(pair, model.colour, prep, &*m));
  SILHOUETTE_RETURN_IF_ERROR(Score(model, *m, scored, times));
  return std::optional<StereoMeasurement>(std::move(m).value());
}

Result<StereoMeasurement> StereoRecogniser::MeasureClass(
    const StereoPair& pair, const StereoPairPrep& prep, const StereoClassModel& model,
    const std::function<bool()>& scene_rectified, StereoCandidate* c, StageTimes* times) const {
  const int max_regions = params_.rule == StereoRule::kFused ? 1 + params_.other_regions : 1;
  SILHOUETTE_ASSIGN_OR_RETURN(std::vector<ColourSegmentation> regions,
                              measurer_.FindInLeft(pair, model.colour, max_regions, prep, times));
  // Where the whole scene lines up row for row, a region whose two masks do not (an
  // occluder hides more of it in one view) is measured as its masks are.
  Result<StereoMeasurement> best = measurer_.MeasureRegion(
      pair, model.colour, std::move(regions[0]), times, prep, scene_rectified);
  if (best.ok()) SILHOUETTE_RETURN_IF_ERROR(Score(model, *best, c, times));
  if (regions.size() == 1 || (best.ok() && c->accepted) ||
      best.status().code() == StatusCode::kInvalidArgument) {
    return best;
  }
  ScopedStageTimer timer(times, "other_regions");
  for (size_t k = 1; k < regions.size(); ++k) {
    // Only a region whose colours, with a perfect scale and shape, could reach the score
    // it needs.
    if (CutScoreBound(regions[k].colour_similarity) <
        std::max(params_.min_score, params_.other_region_min_score)) {
      continue;
    }
    // Its right view is its match along the rows, as a marked object's: a fresh colour
    // segmentation of its band would find the larger region again.
    StereoCandidate scored;
    scored.model = c->model;
    SILHOUETTE_ASSIGN_OR_RETURN(
        std::optional<StereoMeasurement> other,
        MeasureFoundRegion(pair, prep, model, regions[k].mask, &scored, times));
    if (!other) continue;  // not seen in the right view, or no scale
    if (scored.accepted && scored.score >= params_.other_region_min_score &&
        (!best.ok() || scored.score > c->score)) {
      *c = std::move(scored);
      best = std::move(*other);
      break;
    }
  }
  return best;
}

Status StereoRecogniser::CheckRelief(const StereoPair& pair, const StereoPairPrep& prep,
                                     const StereoMeasurement& m, StereoCandidate* c,
                                     DisparityCache* disparities, StageTimes* times) const {
  ScopedStageTimer timer(times, "relief");
  SILHOUETTE_ASSIGN_OR_RETURN(
      const SceneDisparity* d,
      DisparityOver(pair, prep, ReliefBox(m.left.mask, params_.disparity.shrink, params_.relief),
                    disparities));
  SILHOUETTE_ASSIGN_OR_RETURN(const RegionRelief relief,
                              MeasureRegionRelief(m.left.mask, *d, params_.relief));
  c->relief_step_fraction = relief.step_fraction;
  c->relief_disparity_px = relief.median_disparity_px;
  if (relief.flat) {
    c->flat = true;
    c->accepted = false;
  }
  return Status::Ok();
}

Status StereoRecogniser::Score(const StereoClassModel& model, const StereoMeasurement& m,
                               StereoCandidate* c, StageTimes* times) const {
  c->silhouette_scale_m = m.silhouette.scale_m;
  if (model.train_silhouette_scale_m > 0) {
    SILHOUETTE_ASSIGN_OR_RETURN(c->silhouette_error_p,
                                ErrorP(model.train_silhouette_scale_m, c->silhouette_scale_m));
    if (params_.rule == StereoRule::kFused && params_.compare_region_scale &&
        model.train_region_silhouette_scale_m > 0) {
      SILHOUETTE_ASSIGN_OR_RETURN(
          const double region_error_p,
          ErrorP(model.train_region_silhouette_scale_m, c->silhouette_scale_m));
      c->silhouette_error_p = std::min(c->silhouette_error_p, region_error_p);
    }
  }
  if (m.thesis_status.ok()) {
    c->scale_m = m.scale.scale_m;
    if (model.train_scale_m > 0) {
      SILHOUETTE_ASSIGN_OR_RETURN(c->error_p, ErrorP(model.train_scale_m, c->scale_m));
    }
  }
  c->colour_similarity = m.left.colour_similarity;
  if (params_.rule == StereoRule::kThesis) {
    if (!m.thesis_status.ok() || model.train_scale_m == 0) {
      c->why_not = !m.thesis_status.ok() ? m.thesis_status.ToString()
                                         : "the class has no D stored (thesis rule)";
      c->measured = false;
      return Status::Ok();
    }
    c->rule_error_p = c->error_p;
    c->score = -c->error_p;  // eq. 3.6: the smallest error names the object
    c->accepted = c->error_p <= params_.max_error_p;
  } else {
    // The silhouette scale where the class has one; D for classes stored before it.
    const double error_p = model.train_silhouette_scale_m > 0 ? c->silhouette_error_p : c->error_p;
    c->rule_error_p = error_p;
    ScopedStageTimer timer(times, "shape");
    c->shape_similarity =
        params_.weight_shape > 0 ? ShapeSimilarity(ShapeFeatures(m.left.boundary), model) : 0;
    c->score = FusedScore(params_, error_p, c->colour_similarity, c->shape_similarity);
    c->accepted = FusedAccepted(params_, c->score, error_p);
  }
  c->measured = true;
  return Status::Ok();
}

Result<StereoRecognition> StereoRecogniser::Recognise(
    const StereoPair& pair, const std::vector<StereoClassModel>& models) const {
  SILHOUETTE_RETURN_IF_ERROR(params_.Validate());
  SILHOUETTE_RETURN_IF_ERROR(ValidateStereoPair(pair));
  if (models.empty()) return Status::InvalidArgument("models: none to recognise against");
  StereoRecognition out;
  cv::Mat shrunk;
  if (params_.prefilter_shrink > 1) {
    ScopedStageTimer timer(&out.times, "prefilter");
    // Samples, not block means: a mean blends a thin part's colour with what lies behind
    // it into a colour of neither (heldout_dev's desk at 8 m, its top edge ~5 px wide, was
    // not found). A sample keeps the full image's noise, whose tolerance it is given.
    cv::resize(pair.left, shrunk,
               cv::Size(std::max(1, pair.left.cols / params_.prefilter_shrink),
                        std::max(1, pair.left.rows / params_.prefilter_shrink)),
               0, 0, cv::INTER_NEAREST);
  }
  StereoPairPrep prep;
  {
    ScopedStageTimer timer(&out.times, "prepare");
    prep = measurer_.PreparePair(pair);
  }
  // Whether the whole scene lines up row for row (phase correlation), computed when
  // first asked.
  std::optional<bool> rectified;
  const std::function<bool()> scene_rectified = [&]() {
    if (!rectified) {
      ScopedStageTimer timer(&out.times, "scene_rows");
      rectified = std::abs(VerticalShift(pair)) <= params_.measurer.silhouette.max_row_offset_px;
    }
    return *rectified;
  };
  std::vector<std::optional<StereoMeasurement>> measurements(models.size());
  int colours_found = 0, unrectified = 0;
  Status last_unrectified;
  for (size_t i = 0; i < models.size(); ++i) {
    StereoCandidate c;
    c.model = static_cast<int>(i);
    if (!shrunk.empty()) {
      ScopedStageTimer timer(&out.times, "prefilter");
      // The full image's tolerance: its samples carry the full image's noise.
      Result<ColourSegmentation> found =
          prefilter_.Segment(shrunk, models[i].colour, prep.left_sigma);
      if (found.status().code() == StatusCode::kNotFound) {
        c.why_not = "colours not in the image (pre-filter): " + found.status().message();
        out.candidates.push_back(std::move(c));
        continue;
      }
    }
    Result<StereoMeasurement> m =
        MeasureClass(pair, prep, models[i], scene_rectified, &c, &out.times);
    if (!m.ok()) {
      if (m.status().code() == StatusCode::kInvalidArgument) return m.status();
      c.why_not = m.status().ToString();
      if (m.status().code() != StatusCode::kNotFound) ++colours_found;
      if (IsUnrectifiedRefusal(m.status())) {
        ++unrectified;
        last_unrectified = m.status();
      }
      out.candidates.push_back(std::move(c));
      continue;
    }
    ++colours_found;
    if (c.measured) measurements[i] = std::move(m).value();
    out.candidates.push_back(std::move(c));
  }
  // Every class whose colours were found saw silhouettes on different rows: the pair
  // is unrectified if the whole scene says so too; else the colours found different
  // things in the two views, and those classes are merely unmeasured.
  if (colours_found > 0 && unrectified == colours_found && !scene_rectified()) {
    return last_unrectified;
  }
  DisparityCache disparities;
  if (params_.rule == StereoRule::kFused && params_.cut_background) {
    // Suspected leaks, the most promising first, while a cut could still give an
    // answer better than the best accepted one: the cut never changes an answer it skips.
    double best_accepted = -1;
    std::vector<StereoCandidate*> suspects;
    for (StereoCandidate& c : out.candidates) {
      if (c.accepted) best_accepted = std::max(best_accepted, c.score);
      if (c.measured && LeakSuspected(models[c.model], c)) suspects.push_back(&c);
    }
    const auto bound = [&](const StereoCandidate* c) {
      return CutScoreBound(c->colour_similarity);
    };
    std::stable_sort(suspects.begin(), suspects.end(),
                     [&](auto* a, auto* b) { return bound(a) > bound(b); });
    for (StereoCandidate* c : suspects) {
      if (bound(c) <= best_accepted) break;
      SILHOUETTE_RETURN_IF_ERROR(CutBackgroundAndRescore(
          pair, prep, models[c->model], c, &*measurements[c->model], &disparities, &out.times));
      if (c->accepted) best_accepted = std::max(best_accepted, c->score);
    }
  }

  std::stable_sort(out.candidates.begin(), out.candidates.end(),
                   [](const StereoCandidate& a, const StereoCandidate& b) {
                     if (a.measured != b.measured) return a.measured;
                     return a.score > b.score;
                   });
  // The best candidate answers when it is accepted; under kFused, one refused for lying
  // flat on its surroundings gives way to the next.
  int best = 0;
  for (int i = 0; i < static_cast<int>(out.candidates.size()); ++i) {
    StereoCandidate& c = out.candidates[i];
    if (!c.measured) break;
    if (c.accepted && params_.rule == StereoRule::kFused && params_.check_relief) {
      SILHOUETTE_RETURN_IF_ERROR(
          CheckRelief(pair, prep, *measurements[c.model], &c, &disparities, &out.times));
    }
    if (!c.flat) {
      best = i;
      if (c.accepted) out.answer = i;
      break;
    }
  }
  if (!out.candidates.empty() && out.candidates[best].measured) {
    out.measurement = std::move(measurements[out.candidates[best].model]);
  }
  return out;
}

}  // namespace silhouette
