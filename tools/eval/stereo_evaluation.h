// The stereo evaluation of Byeon 2010 sec. 4 (Table 4.1) on rendered pairs
// (tools/sim/stereo_scenes.h): the 11 non-textured objects, each trained from
// `train_pairs` labelled pairs at the base condition (StereoExampleMaker on the
// ground-truth mask), then tested under the thesis's five conditions (illumination,
// occlusion up to 20 %, scale 0.5x-2x, roll, yaw), 10 steps each, `pairs_per_step`
// pairs per step (the thesis: 20) in rooms the training never saw. Three recognisers
// answer every test pair:
//   thesis: StereoRecogniser, rule kThesis (colour segmentation, smallest errorP);
//   fused:  StereoRecogniser, rule kFused (ours: also colour and silhouette similarity);
//   shape context: the class whose colours segment an object and whose training
//           outlines are nearest by ShapeContextMatcher (2D shape instead of 3D scale,
//           the thesis's baseline).
// Each answer is correct (the true class), a false positive (another class) or a false
// negative (none). Also the 3D scale: D of the true class's measurement against the
// same matched features with the renderer's true disparity. Not thread-safe in itself;
// runs its own worker threads.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "silhouette/core/result.h"
#include "tools/eval/stereo_fused_fit.h"

namespace silhouette::eval {

struct StereoEvalOptions {
  std::string data_dir;  // holds meshes_sweethome3d/ (and meshes_robot/)
  // Objects by name (sim::StereoObjects()); empty = all 11.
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
  // When > 0, the fused rule's weights are also fitted (FitFusedWeights) on validation
  // pairs: every test step's condition in this many rooms of their own (neither
  // training nor test rooms). Reported beside the tables, which keep the defaults.
  int fit_rooms = 0;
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
};

struct ScaleError {
  std::string object;
  int pairs = 0;                 // test pairs where the true class was measured
  double median_percent = 0;     // |D - D_truth| / D_truth * 100
  double p90_percent = 0;
  double within_3_percent = 0;   // share of pairs within 3 %
  double mean_distance_m = 0;
  double mean_d_m = 0, mean_truth_d_m = 0, true_extent_m = 0;  // extent: max vertex distance
};

struct StereoEvalReport {
  std::vector<std::string> objects, conditions;
  std::map<std::string, int> training_examples;  // per object, pairs that gave an example
  // Per object, each example's D and silhouette scale (m), and the mesh's extent.
  std::map<std::string, std::vector<std::pair<double, double>>> training_scales;
  std::map<std::string, double> training_extent_m;
  std::vector<std::string> training_failures;
  std::vector<RuleTable> tables;                 // thesis, fused, shape context
  std::vector<ScaleError> scale_errors;          // per object, pairs within 2 m
  ScaleError scale_overall;
  // The same for the silhouette scale against its truth (TruthSilhouetteScale).
  std::vector<ScaleError> silhouette_scale_errors;
  ScaleError silhouette_scale_overall;
  bool fitted = false;
  FusedFit fused_fit;                            // when fit_rooms > 0
  int test_pairs = 0;
  double render_ms = 0;                          // mean per pair
  double recognise_ms_thesis = 0, recognise_ms_fused = 0, shape_context_ms = 0;  // mean per pair
  double wall_seconds = 0;
};

Result<StereoEvalReport> RunStereoEvaluation(const StereoEvalOptions& options,
                                             std::ostream* progress);
std::string FormatStereoMarkdown(const StereoEvalReport& report, const StereoEvalOptions& options);

}  // namespace silhouette::eval
