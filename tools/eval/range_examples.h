// Labelled contours with their features for the range evaluation (Stiene 2006 sec. 5):
// training examples from ExampleLabeller under the three default training views, test
// examples from the scanner's own view labelled by MeasureContourTruth ("most of the
// pixels inside come from the object"). Scans are generated in index order until the
// requested counts are reached; the result depends on the seed alone, not on the
// number of threads.
#pragma once

#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "silhouette/classify/combination.h"
#include "silhouette/core/result.h"
#include "silhouette/descriptors/contour_descriptors.h"
#include "tools/eval/range_dataset.h"
#include "tools/sim/mesh_catalog.h"

namespace silhouette::eval {

// Below this coverage a test positive is a fragment of a split person (the labeller's
// default positive_min_coverage).
inline constexpr double kFragmentCoverage = 0.7;

struct Example {
  int scan = 0;  // index of its scan in the stream: its views are grouped in training
  bool positive = false;
  double coverage = 0;       // of the person's rendered pixels inside the contour
  ContourFeatures features;  // a descriptor is absent when the contour is degenerate for it
};

// Feature extraction cost per descriptor (thread CPU time). Thread-safe.
class FeatureCost {
 public:
  void Add(DescriptorKind kind, double ms);
  double MsPerContour(DescriptorKind kind) const;  // 0 when none was measured
  int Contours() const;                            // of the most measured descriptor

 private:
  mutable std::mutex mutex_;  // guards the maps
  std::map<DescriptorKind, double> ms_;
  std::map<DescriptorKind, int> count_;
};

// Thread CPU time of the calling thread in milliseconds: unlike wall time it does not
// grow when other processes share the cores.
double ThreadCpuMs();

// Every descriptor of `kinds` for `contour`; degenerate ones left out. Adds each
// descriptor's time to `cost` (may be null).
ContourFeatures ComputeFeatures(const ContourDescriptors& descriptors, const Contour& contour,
                                const std::vector<DescriptorKind>& kinds, FeatureCost* cost);

// The scores with each missing one replaced by (lowest present score - 1), so that a
// contour without a feature ranks below every other; *missing counts them (may be null).
std::vector<double> FillLowest(const std::vector<std::optional<double>>& scores, int* missing);

// Test accuracy (decision score >= threshold) and ROC AUC (ComputeRoc) of scores.
struct ScoreMetrics {
  double accuracy = 0;
  double auc = 0;
};
// InvalidArgument when sizes differ or a class is missing (ComputeRoc's preconditions).
Result<ScoreMetrics> EvaluateScores(const std::vector<double>& scores,
                                    const std::vector<int>& labels, double threshold);

struct ExampleCollector {
  struct Params {
    bool train = true;  // training stream (three views) or test stream (one view)
    int positives = 200;
    int negatives = 700;
    int max_scans = 1500;
    // > 0: exactly scans 0 .. scans-1 of the stream with every example they give (a
    // class trained from a few marked scans); positives and negatives are then ignored.
    int scans = 0;
    RangeSceneOptions scenes;
    int threads = 1;
    uint64_t seed = 1;
  };
};

struct CollectedExamples {
  std::vector<Example> examples;  // scan by scan, in the labeller's order
  int scans = 0;
  int positives = 0, negatives = 0;
  int fragment_positives = 0;  // test positives with coverage < 0.7 (split persons)
  double capture_ms = 0;       // summed over the scans
};

// Scans 0, 1, ... of the stream until `positives` and `negatives` are reached (extra
// ones of a scan are dropped), or exactly params.scans scans when that is set.
// FailedPrecondition when max_scans do not give them, or the given scans hold no
// positive or no negative;
// errors of the scans and the segmentation. `log` gets a line now and then (may be empty).
Result<CollectedExamples> CollectExamples(const sim::MeshCatalog& catalog,
                                          const ContourDescriptors& descriptors,
                                          const ExampleCollector::Params& params, FeatureCost* cost,
                                          const std::function<void(const std::string&)>& log);

}  // namespace silhouette::eval
