// The stereo evaluation of Byeon 2010 sec. 4 (Table 4.1) on rendered pairs
// (tools/sim/stereo_scenes.h): the 11 non-textured objects of a split, each trained from
// `train_pairs` labelled pairs at the base condition (StereoExampleMaker on the
// ground-truth mask), then tested under the thesis's five conditions (illumination,
// occlusion up to 20 %, scale 0.5x-2x, roll, yaw), 10 steps each, `pairs_per_step`
// pairs per step, every test pair in a room of its own that the training never saw;
// and `negatives_per_object` rooms per object shown without it (no registered object:
// the right answer is none). Three recognisers answer every pair:
//   thesis: StereoRecogniser, rule kThesis (colour segmentation, smallest errorP);
//   fused:  StereoRecogniser, rule kFused (ours: also colour and silhouette similarity);
//   shape context: the class whose colours segment an object and whose training
//           outlines are nearest by ShapeContextMatcher (2D shape instead of 3D scale,
//           the thesis's baseline).
// Each answer is correct (the true class), a false positive (another class) or a false
// negative (none). The 3D scale (D and the silhouette scale) of the true class's
// measurement is compared with the renderer's truth: the largest distance between two
// of the object's visible 3D points (VisibleExtent), over every test pair within 2 m.
// Splits (docs/STEREO.md): development (objects, rooms and seeds that decisions are
// made on; its own validation rooms fit the fused weights) and test (other object
// meshes and colours, other rooms; run to report only). Not thread-safe in itself;
// runs its own worker threads.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "silhouette/core/result.h"
#include "tools/eval/stereo_fused_fit.h"
#include "tools/eval/stereo_losses.h"
#include "tools/sim/stereo_scenes.h"

namespace silhouette::eval {

struct StereoEvalOptions {
  std::string data_dir;  // holds meshes_sweethome3d/ (and meshes_robot/)
  // The object set and rooms (file comment).
  sim::StereoSplit split = sim::StereoSplit::kDevelopment;
  // Objects by name (sim::StereoObjects(split)); empty = all 11.
  std::vector<std::string> objects;
  // Conditions by name ("illumination", "occlusion", "scale", "roll", "yaw"); empty = all.
  std::vector<std::string> conditions;
  int train_pairs = 3;
  int pairs_per_step = 2;
  // Steps per condition taken (1..10, spread evenly over the 10): fewer for quick runs.
  int steps = 10;
  // Shape context's resampling (ShapeContextMatcher::Params::samples): 50 keeps it at
  // ~2 ms per comparison.
  int shape_context_samples = 50;
  int threads = 1;
  uint64_t seed = 1;
  // When set, one CSV row per (test pair, class) of the fused rule's candidates is
  // written here: for finding out why a pair was missed.
  std::string candidates_csv;
  // Rooms per object shown without the object, under the test conditions in turn.
  int negatives_per_object = 10;
  // When > 0 (development split only), the fused rule's weights are also fitted
  // (FitFusedWeights) on validation pairs: every test step's condition in this many
  // rooms of their own, and as many object-free rooms per object as negatives_per_object
  // per room. Reported beside the tables, which keep the defaults.
  int fit_rooms = 0;
  // With fit_rooms: the fit is written to this file as the C++ header of the fused
  // rule's defaults (silhouette/stereo/recognise/fused_rule_fit.h): how defaults change.
  std::string write_fit;
  Status Validate() const;
};

struct Outcome {
  int correct = 0, false_positive = 0, false_negative = 0;
  int total() const { return correct + false_positive + false_negative; }
  void Add(const Outcome& o) {
    correct += o.correct;
    false_positive += o.false_positive;
    false_negative += o.false_negative;
  }
};

// One recogniser's Table 4.1: outcome per (object, condition).
struct RuleTable {
  std::string rule;  // "thesis", "fused", "shape context"
  std::map<std::string, std::map<std::string, Outcome>> cells;  // object -> condition -> outcome
  Outcome overall;
  // Pairs without a registered object: correct = no answer, false_positive = any.
  Outcome negatives;
};

struct ScaleError {
  std::string object;
  int pairs = 0;     // test pairs within 2 m
  int measured = 0;  // of them, those where the true class was measured
  // |D - D_truth| / D_truth * 100 over all `pairs` (an unmeasured pair counts as an
  // infinite error: the percentile is "inf" when it falls on one).
  double median_percent = 0;
  double p90_percent = 0;
  double measured_median_percent = 0, measured_p90_percent = 0;  // over the measured only
  double within_3_percent = 0;                                   // share of pairs within 3 %
  double mean_distance_m = 0;
  double mean_d_m = 0, mean_truth_d_m = 0, true_extent_m = 0;  // extent: max vertex distance
};

// The header write_fit produces: the fitted fields, and the command that fitted them.
std::string FusedRuleFitHeader(const FusedFit& fit, const StereoEvalOptions& options);

struct StereoEvalReport {
  std::vector<std::string> objects, conditions;
  std::map<std::string, int> training_examples;  // per object, pairs that gave an example
  // Per object, each example's D and silhouette scale (m), and the mesh's extent.
  std::map<std::string, std::vector<std::pair<double, double>>> training_scales;
  std::map<std::string, double> training_extent_m;
  std::vector<std::string> training_failures;
  std::vector<RuleTable> tables;         // thesis, fused, shape context
  std::vector<ScaleError> scale_errors;  // per object, pairs within 2 m
  ScaleError scale_overall;
  // The same for the silhouette scale.
  std::vector<ScaleError> silhouette_scale_errors;
  ScaleError silhouette_scale_overall;
  // The fused rule's misses among the positive pairs, by why (tools/eval/stereo_losses.h,
  // indexed by FusedLoss), with the false positives among them; and its answers on the
  // object-free pairs, by class.
  std::vector<int> fused_losses = std::vector<int>(kFusedLosses, 0);
  std::vector<int> fused_losses_false_positive = std::vector<int>(kFusedLosses, 0);
  std::map<std::string, int> fused_object_free_answers;
  bool fitted = false;
  FusedFit fused_fit;  // when fit_rooms > 0
  int test_pairs = 0, negative_pairs = 0;
  double render_ms = 0;                                                          // mean per pair
  double recognise_ms_thesis = 0, recognise_ms_fused = 0, shape_context_ms = 0;  // mean per pair
  double wall_seconds = 0;
};

Result<StereoEvalReport> RunStereoEvaluation(const StereoEvalOptions& options,
                                             std::ostream* progress);
std::string FormatStereoMarkdown(const StereoEvalReport& report, const StereoEvalOptions& options);

}  // namespace silhouette::eval
