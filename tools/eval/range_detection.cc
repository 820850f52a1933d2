#include "tools/eval/range_detection.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <map>

#include "silhouette/classify/combination.h"
#include "silhouette/detect/candidate_generator.h"
#include "silhouette/detect/detector.h"
#include "silhouette/detect/segmenter.h"
#include "tools/eval/parallel.h"
#include "tools/eval/range_examples.h"

namespace silhouette::eval {
namespace {

std::string Fixed(double v, int digits = 2) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

// Classifier k of the model says "person" for these features: k < size the descriptor
// alone, k == size c7, k == size + 1 c7 without Eigen-CSS.
bool Decides(const ClassModel& model, size_t k, const ContourFeatures& features) {
  if (k >= model.descriptors.size()) {
    const std::optional<CombinedVote> vote = CombineVotes(
        model,
        k == model.descriptors.size() ? std::vector<DescriptorKind>{} : WithoutEigenCss(model),
        features);
    return vote && vote->margin() >= 0;
  }
  const DescriptorModel& d = model.descriptors[k];
  auto it = features.find(d.kind);
  return it != features.end() && d.svm.Decide(d.ClassifierInput(it->second));
}

struct ScanOutcome {
  Status status;
  // Per classifier (descriptors, then c7).
  std::vector<bool> tp;
  std::vector<int> fp;
  std::vector<double> feature_ms;
  StageTimes times;
  double capture_ms = 0;
  std::string missed;          // c7 miss or false positives, for the report
  bool one_candidate = false;  // some candidate is >= 50 % person and holds >= 70 % of it
  RangeScan conditions;        // the scan's conditions (scan data dropped)
  // Fig. 9: [classifier][below ? 0 : 1][fraction].
  std::vector<std::array<std::vector<bool>, 2>> recognised;
};

// Whether each classifier recognises the (cut) person in `scan`: some contour that is
// mostly the person is decided positive.
std::vector<bool> RecogniseCut(const Scan& scan, const std::vector<uint8_t>& marked,
                               const ClassModel& model, const ContourDescriptors& descriptors,
                               const Segmenter& segmenter, Status* status) {
  const size_t n = model.descriptors.size() + 2;
  std::vector<bool> out(n, false);
  Result<LabelGrid> labels = segmenter.Label(scan);
  if (!labels.ok()) {
    // Nothing left above the floor: recognised by nobody.
    if (labels.status().code() != StatusCode::kFailedPrecondition) *status = labels.status();
    return out;
  }
  Result<ViewSegmentation> view =
      segmenter.SegmentView(scan, *labels, Eigen::Isometry3d::Identity());
  if (!view.ok()) {
    *status = view.status();
    return out;
  }
  // The detector's candidates: contours and unions of contours connected in 3D.
  Result<ViewCandidates> candidates = CandidateGenerator({}).Generate(scan, *view);
  if (!candidates.ok()) {
    *status = candidates.status();
    return out;
  }
  std::vector<DescriptorKind> kinds;
  for (const DescriptorModel& d : model.descriptors) kinds.push_back(d.kind);
  for (const Candidate& candidate : candidates->candidates) {
    const Contour& contour = candidate.contour;
    if (!MeasureContourTruth(contour, view->image, marked).positive()) continue;
    const ContourFeatures f = ComputeFeatures(descriptors, contour, kinds, nullptr);
    for (size_t k = 0; k < n; ++k) out[k] = out[k] || Decides(model, k, f);
  }
  return out;
}

ScanOutcome RunScan(const sim::MeshCatalog& catalog, const ContourDescriptors& descriptors,
                    const Detector& detector, const DetectionSetup& setup, int s) {
  const ClassModel& model = *setup.model;
  const size_t d = model.descriptors.size();  // index of c7; d + 1: c7 without Eigen-CSS
  const size_t n = d + 2;
  ScanOutcome out;
  out.tp.assign(n, false);
  out.fp.assign(n, 0);
  out.feature_ms.assign(n, 0);
  const int index = setup.first_index + s;
  Result<RangeScan> scan = MakeRangeScan(catalog, setup.scenes, false, index, setup.seed);
  if (!scan.ok()) {
    out.status = scan.status().WithPrefix("detection scan " + std::to_string(s));
    return out;
  }
  out.capture_ms = scan->capture_ms;
  // The library's pipeline as the service runs it: one view, c7 over all descriptors.
  Result<Recognition> rec = detector.Run(scan->scan.scan, {setup.model}, Detector::Options{});
  if (!rec.ok()) {
    out.status = rec.status().WithPrefix("detection scan " + std::to_string(s));
    return out;
  }
  out.times = rec->times;
  const RangeImage& image = rec->views.at(0).image;
  // One candidate: some candidate the detector classified (a contour or a union) is
  // the person, whole.
  Result<ViewCandidates> candidates =
      detector.candidates().Generate(scan->scan.scan, rec->views[0]);
  if (!candidates.ok()) {
    out.status = candidates.status().WithPrefix("detection scan " + std::to_string(s));
    return out;
  }
  for (const Candidate& candidate : candidates->candidates) {
    const ContourTruth t = MeasureContourTruth(candidate.contour, image, scan->marked);
    out.one_candidate = out.one_candidate || (t.positive() && t.coverage >= kFragmentCoverage);
  }
  std::string c7_fp;
  for (const Detection& det : rec->detections) {
    // Scored by the detection's own pixels (pixel -> point map), not by contour index,
    // so that detections the detector composes itself are scored the same way.
    if (det.view_index < 0 || det.view_index >= static_cast<int>(rec->views.size())) {
      out.status =
          Status::Internal("detection scan " + std::to_string(s) +
                           ": detection of an unknown view " + std::to_string(det.view_index));
      return out;
    }
    const ContourTruth t =
        MeasureContourTruth(det.contour, rec->views[det.view_index].image, scan->marked);
    if (t.positive()) {
      out.tp[d] = true;
    } else {
      ++out.fp[d];
      c7_fp += " fp contour " + std::to_string(det.contour_index) + " (person " +
               Fixed(100 * std::max(0.0, t.fraction), 0) + " %, " + Fixed(det.contour.area_px, 0) +
               " px, margin " + Fixed(det.score - det.threshold) + ")";
    }
  }
  // Each descriptor alone on the same candidates (no suppression: any positive
  // decision on a candidate that is not the person is a false positive).
  std::string person;
  for (size_t c = 0; c < candidates->candidates.size(); ++c) {
    const Contour& contour = candidates->candidates[c].contour;
    ContourFeatures f;
    for (size_t k = 0; k < d; ++k) {
      const double t0 = ThreadCpuMs();
      Result<FeatureVector> v =
          descriptors.Compute(model.descriptors[k].kind, ToFloatPoints(contour));
      out.feature_ms[k] += ThreadCpuMs() - t0;
      if (v.ok()) f.emplace(model.descriptors[k].kind, std::move(v).value());
    }
    const ContourTruth t = MeasureContourTruth(contour, image, scan->marked);
    for (size_t k = 0; k < n; ++k) {
      if (k == d || !Decides(model, k, f)) continue;
      if (t.positive()) {
        out.tp[k] = true;
      } else {
        ++out.fp[k];
      }
    }
    if (t.positive()) {
      const std::optional<CombinedVote> vote = CombineVotes(model, {}, f);
      person += " person candidate " + std::to_string(c) + " (" + Fixed(100 * t.fraction, 0) +
                " % person, holds " + Fixed(100 * t.coverage, 0) + " % of it, " +
                Fixed(contour.area_px, 0) + " px, c7 margin " +
                (vote ? Fixed(vote->margin()) : std::string("none")) + ")";
    }
  }
  out.feature_ms[d] = rec->times.Get(kStageFeatures);
  for (size_t k = 0; k < d; ++k) {
    if (model.descriptors[k].kind != DescriptorKind::kEigenCss)
      out.feature_ms[d + 1] += out.feature_ms[k];
  }
  if (!out.tp[d] || out.fp[d] > 0) {
    // The scene's conditions, to see which of them a miss goes with.
    std::string conditions = Fixed(scan->person_height_m) + " m, " +
                             Fixed(scan->person_range_m, 1) + " m away" +
                             (scan->outdoor ? ", outdoors" : "");
    if (scan->carrying) conditions += ", carrying";
    if (scan->in_contact) conditions += ", in contact";
    if (scan->occluded_fraction > 0) {
      conditions += ", " + Fixed(100 * scan->occluded_fraction, 0) + " % hidden";
    }
    out.missed = "scan " + std::to_string(s) + " (" + scan->person_model + ", " + conditions +
                 ", " + std::to_string(rec->views[0].contours.size()) +
                 " contours): " + (out.tp[d] ? "detected" : "MISSED") + ";" +
                 (person.empty() ? std::string(" no contour is mostly the person") : person) +
                 c7_fp;
  }
  // Fig. 9: cut from below and from above (heights from the true pose; the scan the
  // pipeline sees keeps its own).
  out.recognised.assign(n, {});
  for (int dir = 0; dir < 2; ++dir) {
    for (double fraction : setup.cut_fractions) {
      Scan cut = scan->scan.scan;
      std::vector<uint8_t> marked = scan->marked;
      cut.pose = scan->true_pose;
      CutAway(cut, marked, fraction, dir == 0);
      cut.pose = scan->scan.scan.pose;
      Status status;
      const std::vector<bool> r =
          RecogniseCut(cut, marked, model, descriptors, detector.segmenter(), &status);
      if (!status.ok()) {
        out.status = status.WithPrefix("occlusion of scan " + std::to_string(s));
        return out;
      }
      for (size_t k = 0; k < n; ++k) out.recognised[k][dir].push_back(r[k]);
    }
  }
  out.conditions = std::move(scan).value();
  out.conditions.scan = {};
  out.conditions.marked = {};
  return out;
}

}  // namespace

std::vector<DescriptorKind> WithoutEigenCss(const ClassModel& model) {
  std::vector<DescriptorKind> kinds;
  for (const DescriptorModel& m : model.descriptors) {
    if (m.kind != DescriptorKind::kEigenCss) kinds.push_back(m.kind);
  }
  return kinds;
}

void SummariseOcclusion(const std::vector<std::vector<bool>>& recognised,
                        const std::vector<double>& fractions, std::vector<double>* share,
                        double* mean_max) {
  share->assign(fractions.size(), 0.0);
  double sum_max = 0;
  for (const std::vector<bool>& scan : recognised) {
    double largest = 0;
    for (size_t f = 0; f < fractions.size() && f < scan.size(); ++f) {
      if (scan[f]) (*share)[f] += 1;
    }
    for (size_t f = 0; f < fractions.size() && f < scan.size() && scan[f]; ++f) {
      largest = fractions[f];
    }
    sum_max += largest;
  }
  const double n = std::max<size_t>(1, recognised.size());
  for (double& v : *share) v /= n;
  *mean_max = sum_max / n;
}

Status RunDetectionScans(const sim::MeshCatalog& catalog, const ContourDescriptors& descriptors,
                         const DetectionSetup& setup, RangeReport* report,
                         const std::function<void(const std::string&)>& log) {
  const ClassModel& model = *setup.model;
  const size_t d = model.descriptors.size();
  const size_t n = d + 2;
  std::vector<ScanOutcome> outcomes(setup.scans);
  // The service's defaults (for the lidar, its least contour area: range_protocol.h).
  Detector::Params detector_params;
  detector_params.segment = SegmenterParamsFor(setup.scenes.sensor, setup.scenes.lidar);
  const Detector detector(detector_params);
  ParallelFor(setup.scans, setup.threads, [&](int s) {
    outcomes[s] = RunScan(catalog, descriptors, detector, setup, s);
    if (log) {
      log("  detection scan " + std::to_string(s) +
          (outcomes[s].status.ok() ? (outcomes[s].tp[d] ? ": c7 tp" : ": c7 missed") +
                                         std::string(", c7 fp ") + std::to_string(outcomes[s].fp[d])
                                   : ": " + outcomes[s].status.ToString()));
    }
  });
  for (const ScanOutcome& o : outcomes) SILHOUETTE_RETURN_IF_ERROR(o.status);
  report->detections.assign(n, {});
  for (size_t k = 0; k < n; ++k) {
    DetectionRow& row = report->detections[k];
    row.name = k == d       ? "c7"
               : k == d + 1 ? "c7 without eigen_css"
                            : std::string(DescriptorName(model.descriptors[k].kind));
    row.scans = setup.scans;
    for (const ScanOutcome& o : outcomes) {
      row.tp += o.tp[k];
      row.fp += o.fp[k];
      row.feature_ms_per_scan += o.feature_ms[k] / setup.scans;
    }
  }
  report->stage_ms = {};
  DetectionConditions& cond = report->detection_conditions;
  cond = {};
  cond.scans = setup.scans;
  for (const ScanOutcome& o : outcomes) {
    const RangeScan& c = o.conditions;
    cond.one_candidate += o.one_candidate;
    cond.short_persons += c.person_height_m <= 1.5;
    cond.carrying += c.carrying;
    cond.in_contact += c.in_contact;
    cond.ceilings += c.has_ceiling;
    cond.occluded += c.occluded_fraction > 0.1;
    cond.max_occlusion = std::max(cond.max_occlusion, c.occluded_fraction);
    cond.mean_occlusion += c.occluded_fraction / setup.scans;
    cond.max_floor_tilt_deg = std::max(cond.max_floor_tilt_deg, c.floor_tilt_deg);
    cond.outdoor += c.outdoor;
    const size_t bin = static_cast<size_t>(std::max(0.0, c.person_range_m / kRangeBinM));
    if (bin >= cond.scans_by_range.size()) {
      cond.scans_by_range.resize(bin + 1, 0);
      cond.found_by_range.resize(bin + 1, 0);
    }
    ++cond.scans_by_range[bin];
    cond.found_by_range[bin] += o.tp[d];
  }
  for (const ScanOutcome& o : outcomes) {
    report->detection_capture_ms += o.capture_ms / setup.scans;
    for (const auto& [stage, ms] : o.times.ms) report->stage_ms.Add(stage, ms / setup.scans);
    if (!o.missed.empty()) report->missed.push_back(o.missed);
  }
  if (!setup.cut_fractions.empty()) {
    report->occlusion.assign(n, {});
    for (size_t k = 0; k < n; ++k) {
      OcclusionRow& row = report->occlusion[k];
      row.name = report->detections[k].name;
      for (int dir = 0; dir < 2; ++dir) {
        std::vector<std::vector<bool>> per_scan;
        for (const ScanOutcome& o : outcomes) per_scan.push_back(o.recognised[k][dir]);
        SummariseOcclusion(per_scan, setup.cut_fractions, dir == 0 ? &row.below : &row.above,
                           dir == 0 ? &row.mean_max_below : &row.mean_max_above);
      }
    }
  }
  return Status::Ok();
}

}  // namespace silhouette::eval
