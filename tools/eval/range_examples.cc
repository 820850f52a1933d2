#include "tools/eval/range_examples.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <limits>

#include "silhouette/classify/roc.h"
#include "silhouette/detect/candidate_generator.h"
#include "silhouette/detect/example_labeller.h"
#include "silhouette/detect/segmenter.h"
#include "tools/eval/parallel.h"

namespace silhouette::eval {
namespace {

// Labelled, featured contours of one scan.
struct ScanExamples {
  Status status;
  std::vector<Example> examples;
  double capture_ms = 0;
};

ScanExamples ExamplesOfScan(const sim::MeshCatalog& catalog, const ContourDescriptors& descriptors,
                            const ExampleCollector::Params& params, int index, FeatureCost* cost) {
  ScanExamples out;
  Result<RangeScan> scan = MakeRangeScan(catalog, params.scenes, params.train, index, params.seed);
  if (!scan.ok()) {
    out.status = scan.status().WithPrefix("scan " + std::to_string(index));
    return out;
  }
  out.capture_ms = scan->capture_ms;
  const std::vector<DescriptorKind> kinds = AllDescriptors();
  if (std::none_of(scan->marked.begin(), scan->marked.end(), [](uint8_t m) { return m != 0; })) {
    return out;  // the person fell outside the field of view: no examples
  }
  if (params.train) {
    // The library's own labelling under the three training views (sec. 5).
    ExampleLabeller::Params labeller_params;
    labeller_params.segment = SegmenterParamsFor(params.scenes.sensor, params.scenes.lidar);
    const ExampleLabeller labeller(labeller_params);
    Result<std::vector<LabelledContour>> labelled = labeller.Label(scan->scan.scan, scan->marked);
    if (!labelled.ok()) {
      out.status = labelled.status().WithPrefix("scan " + std::to_string(index));
      return out;
    }
    for (const LabelledContour& lc : *labelled) {
      Example e;
      e.positive = lc.positive;
      e.features = ComputeFeatures(descriptors, lc.contour, kinds, cost);
      out.examples.push_back(std::move(e));
    }
    return out;
  }
  // Test: the scanner's own view, every candidate labelled by its majority.
  const Segmenter segmenter(SegmenterParamsFor(params.scenes.sensor, params.scenes.lidar));
  Result<LabelGrid> labels = segmenter.Label(scan->scan.scan);
  if (!labels.ok()) {
    out.status = labels.status().WithPrefix("scan " + std::to_string(index));
    return out;
  }
  Result<ViewSegmentation> view =
      segmenter.SegmentView(scan->scan.scan, *labels, Eigen::Isometry3d::Identity());
  if (!view.ok()) {
    out.status = view.status().WithPrefix("scan " + std::to_string(index));
    return out;
  }
  // Every candidate the detector classifies: the contours and their unions.
  Result<ViewCandidates> candidates = CandidateGenerator({}).Generate(scan->scan.scan, *view);
  if (!candidates.ok()) {
    out.status = candidates.status().WithPrefix("scan " + std::to_string(index));
    return out;
  }
  for (const Candidate& candidate : candidates->candidates) {
    const Contour& contour = candidate.contour;
    const ContourTruth truth = MeasureContourTruth(contour, view->image, scan->marked);
    if (truth.fraction < 0) continue;  // no scan point behind it
    Example e;
    e.positive = truth.positive();
    e.coverage = truth.coverage;
    e.features = ComputeFeatures(descriptors, contour, kinds, cost);
    out.examples.push_back(std::move(e));
  }
  return out;
}

}  // namespace

void FeatureCost::Add(DescriptorKind kind, double ms) {
  std::lock_guard<std::mutex> lock(mutex_);
  ms_[kind] += ms;
  ++count_[kind];
}

double FeatureCost::MsPerContour(DescriptorKind kind) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = count_.find(kind);
  return it == count_.end() || it->second == 0 ? 0 : ms_.at(kind) / it->second;
}

int FeatureCost::Contours() const {
  std::lock_guard<std::mutex> lock(mutex_);
  int n = 0;
  for (const auto& [kind, count] : count_) n = std::max(n, count);
  return n;
}

double ThreadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

ContourFeatures ComputeFeatures(const ContourDescriptors& descriptors, const Contour& contour,
                                const std::vector<DescriptorKind>& kinds, FeatureCost* cost) {
  ContourFeatures out;
  // The conversion is part of every descriptor's cost in the detector; it is tiny.
  const std::vector<cv::Point2f> points = ToFloatPoints(contour);
  for (DescriptorKind kind : kinds) {
    const double t0 = ThreadCpuMs();
    Result<FeatureVector> f = descriptors.Compute(kind, points);
    if (cost != nullptr) cost->Add(kind, ThreadCpuMs() - t0);
    if (f.ok()) out.emplace(kind, std::move(f).value());
  }
  return out;
}

std::vector<double> FillLowest(const std::vector<std::optional<double>>& scores, int* missing) {
  double lowest = std::numeric_limits<double>::infinity();
  int n_missing = 0;
  for (const std::optional<double>& s : scores) {
    if (s) {
      lowest = std::min(lowest, *s);
    } else {
      ++n_missing;
    }
  }
  if (!std::isfinite(lowest)) lowest = 0;
  std::vector<double> out;
  out.reserve(scores.size());
  for (const std::optional<double>& s : scores) out.push_back(s ? *s : lowest - 1);
  if (missing != nullptr) *missing = n_missing;
  return out;
}

Result<ScoreMetrics> EvaluateScores(const std::vector<double>& scores,
                                    const std::vector<int>& labels, double threshold) {
  SILHOUETTE_ASSIGN_OR_RETURN(const RocCurve roc, ComputeRoc(scores, labels));
  int correct = 0;
  for (size_t i = 0; i < scores.size(); ++i) {
    correct += (scores[i] >= threshold) == (labels[i] == 1);
  }
  return ScoreMetrics{static_cast<double>(correct) / static_cast<double>(scores.size()), roc.auc};
}

Result<CollectedExamples> CollectExamples(const sim::MeshCatalog& catalog,
                                          const ContourDescriptors& descriptors,
                                          const ExampleCollector::Params& params, FeatureCost* cost,
                                          const std::function<void(const std::string&)>& log) {
  CollectedExamples out;
  // Batches of scans in parallel, consumed in index order: the outcome does not depend
  // on the number of threads.
  const int batch = std::max(2, 2 * params.threads);
  const bool fixed_scans = params.scans > 0;
  // Enough of both: by counts, or (fixed_scans) when the given scans are all taken.
  auto done = [&] {
    return fixed_scans ? out.scans >= params.scans
                       : out.positives >= params.positives && out.negatives >= params.negatives;
  };
  int next = 0;
  while (!done()) {
    if (fixed_scans && next >= params.scans) break;
    if (next >= params.max_scans) {
      return Status::FailedPrecondition(
          std::string(params.train ? "training" : "test") +
          " data: " + std::to_string(params.max_scans) + " scans gave " +
          std::to_string(out.positives) + " positive and " + std::to_string(out.negatives) +
          " negative contours, " + std::to_string(params.positives) + " and " +
          std::to_string(params.negatives) + " needed (raise max_scans)");
    }
    const int n =
        std::min({batch, params.max_scans - next, fixed_scans ? params.scans - next : batch});
    std::vector<ScanExamples> results(n);
    ParallelFor(n, params.threads, [&](int i) {
      results[i] = ExamplesOfScan(catalog, descriptors, params, next + i, cost);
    });
    for (int i = 0; i < n; ++i) {
      if (done()) break;
      SILHOUETTE_RETURN_IF_ERROR(results[i].status);
      ++out.scans;
      out.capture_ms += results[i].capture_ms;
      for (Example& e : results[i].examples) {
        e.scan = next + i;
        if (!fixed_scans &&
            (e.positive ? out.positives >= params.positives : out.negatives >= params.negatives)) {
          continue;
        }
        ++(e.positive ? out.positives : out.negatives);
        if (!params.train && e.positive && e.coverage < kFragmentCoverage) {
          ++out.fragment_positives;
        }
        out.examples.push_back(std::move(e));
      }
    }
    next += n;
    if (log) {
      log(std::to_string(out.scans) + " scans: " + std::to_string(out.positives) + "/" +
          std::to_string(params.positives) + " positive, " + std::to_string(out.negatives) + "/" +
          std::to_string(params.negatives) + " negative");
    }
  }
  if (out.positives == 0 || out.negatives == 0) {
    return Status::FailedPrecondition(
        std::string(params.train ? "training" : "test") + " data: " + std::to_string(out.scans) +
        " scans gave " + std::to_string(out.positives) + " positive and " +
        std::to_string(out.negatives) + " negative contours; both are needed");
  }
  return out;
}

}  // namespace silhouette::eval
