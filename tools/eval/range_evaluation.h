// The range-scan evaluation of Stiene 2006 sec. 5 on generated mesh scans
// (tools/eval/range_dataset.h), run through the library's own pipeline: Segmenter,
// ExampleLabeller (three training views), ContourDescriptors, ClassTrainer /
// SvmClassifier, the c7 combination and Detector. It produces
//   Table 1: per descriptor and kernel, time per contour, threshold, test accuracy and
//            AUC, the CV-AUC choice marked; c7 from the combined margin;
//   Table 2: 30 (paper) or 40 (wild) test scans with one person: tp / fp per descriptor
//            and c7 (Detector::Run, scored by each detection's own contour pixels),
//            stage times, the share of persons that come out as one candidate;
//   Fig. 8:  test AUC of Eigen-CSS against the number of basis vectors;
//   Fig. 9:  recognition of the person with 0..90 % of it cut away from below / above;
//   floor labelling against ground truth (floor_evaluation.h);
// and ROC / Fig. 8 / Fig. 9 plots as PNG. Not thread-safe in itself; runs its own
// worker threads.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "silhouette/classify/svm_classifier.h"
#include "silhouette/core/result.h"
#include "silhouette/core/stage_timer.h"
#include "silhouette/descriptors/descriptor_kind.h"
#include "tools/eval/floor_evaluation.h"
#include "tools/eval/range_dataset.h"

namespace silhouette::eval {

struct RangeOptions {
  // Shared data folder holding meshes_sweethome3d/ (and meshes_robot/).
  std::string data_dir;
  RangeSceneOptions scenes;
  // Sec. 5: 200 positive and 700 negative training contours, 100 positive and about
  // 1800 negative test contours. Scans are generated until every count is reached.
  int train_positives = 200;
  int train_negatives = 700;
  int test_positives = 100;
  int test_negatives = 1800;
  // Safety stop per stream: an error when the counts are not reached by then.
  int max_scans = 1500;
  // Table 2 and Fig. 9: test scans with one person; 0 = the protocol's (paper: the
  // paper's 30 test images; wild: 40, for its wider spread of conditions).
  int detection_scans = 0;
  // > 0: train from exactly this many marked scans (few-shot), whatever train_positives
  // and train_negatives say.
  int train_scans = 0;
  // Fig. 8: Eigen-CSS basis sizes (EigenCssSpace::Params::max_basis_vectors).
  std::vector<int> basis_sizes = {1, 2, 5, 10, 20, 50, 100, 150, 200};
  // Fig. 9: fractions of the person's height cut away, each from below and from above.
  std::vector<double> cut_fractions = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9};
  // Parts that can be left out of quick runs.
  bool run_detection = true;
  bool run_basis_sweep = true;
  bool run_occlusion = true;
  bool run_floor = true;
  // Floor section: generated scans per floor shape (flat, tilted, uneven), at the
  // resolution and object count of `scenes`.
  int floor_scans_per_shape = 20;
  // Folder for the PNG plots; empty = none.
  std::string plot_dir;
  int threads = 1;
  uint64_t seed = 1;

  // OK, or InvalidArgument naming the bad field.
  Status Validate() const;
};

// One Table 1 row: a descriptor trained with one kernel (or, for c7, the combination
// of the descriptors' CV-chosen models).
struct KernelRow {
  DescriptorKind kind = DescriptorKind::kEigenCss;
  bool combination = false;
  std::string combination_name;  // "combined c7", "c7 without eigen_css"
  Kernel kernel = Kernel::kLinear;
  bool cv_choice = false;    // this kernel has the descriptor's best CV AUC
  double cv_auc = 0;         // training cross-validation
  double threshold = 0;      // best-accuracy threshold on the CV scores (c7: 0 margin)
  double test_accuracy = 0;  // at `threshold`
  double test_auc = 0;       // ComputeRoc of the test scores
  // The same without the fragment positives (a split person's pieces): what the
  // classifier, trained on whole persons, is asked in the paper.
  double test_auc_whole = 0;
  double ms_per_contour = 0;        // feature extraction (c7: sum of the descriptors)
  int test_degenerate = 0;          // test contours without a feature (scored lowest)
  std::vector<double> test_scores;  // per test contour, for the ROC plot
};

// One Table 2 row (descriptor or c7) over the detection scans.
struct DetectionRow {
  std::string name;
  int scans = 0;
  // Scans in which a contour that is mostly the person is decided positive (c7: a
  // detection whose contour's pixels mostly show person points).
  int tp = 0;
  int fp = 0;  // positive decisions on contours that are not mostly the person
  double feature_ms_per_scan = 0;
};

// The detection scans' persons and conditions.
struct DetectionConditions {
  int scans = 0;
  // Persons that come out as one candidate: some contour of the scanner's view is >= 50 %
  // person and holds >= 70 % of the person's rendered pixels (whatever the labeller's
  // thresholds are).
  int one_candidate = 0;
  int short_persons = 0;  // placed height <= 1.5 m
  int carrying = 0;
  int in_contact = 0;
  int ceilings = 0;
  int occluded = 0;  // more than 10 % of the person hidden
  double mean_occlusion = 0, max_occlusion = 0;
  double max_floor_tilt_deg = 0;
  int outdoor = 0;  // scans in open outdoor spaces (lidar64)
  // Per kRangeBinM-wide bin of the person's range: detection scans, and those c7 found.
  std::vector<int> scans_by_range, found_by_range;
};
inline constexpr double kRangeBinM = 5.0;

struct OcclusionRow {
  std::string name;
  // Per cut fraction: the fraction of scans in which the person is still recognised.
  std::vector<double> below;
  std::vector<double> above;
  // Mean over scans of the largest fraction up to which every smaller cut is recognised.
  double mean_max_below = 0;
  double mean_max_above = 0;
};

struct RangeReport {
  // Data.
  int train_scans = 0, test_scans = 0;
  int train_positives = 0, train_negatives = 0, test_positives = 0, test_negatives = 0;
  int test_fragment_positives = 0;     // test positives holding < 70 % of the person
  double scan_ms = 0;                  // mean capture time (scene build + ray casting)
  std::vector<KernelRow> rows;         // per descriptor 3 kernels, then c7
  std::vector<int> test_labels;        // 1 / 0 per test contour
  std::vector<uint8_t> test_fragment;  // 1 for a positive holding < 70 % of the person
  // Table 2.
  std::vector<DetectionRow> detections;
  StageTimes stage_ms;              // mean per detection scan (Detector::Run)
  double detection_capture_ms = 0;  // mean scan simulation per detection scan
  std::vector<std::string> missed;  // one line per scan c7 missed or with an fp
  DetectionConditions detection_conditions;
  // Fig. 8.
  std::vector<std::pair<int, double>> basis_auc;  // (requested basis size, test AUC)
  // Fig. 9.
  std::vector<OcclusionRow> occlusion;
  // Floor labelling (run_floor).
  std::optional<FloorReport> floor;
  std::vector<std::string> notes;
  double wall_seconds = 0;
};

// The detection scans options.detection_scans asks for (0: the protocol's 30 or 40).
int DetectionScans(const RangeOptions& options);

// Runs everything the options ask for; progress lines go to `progress` (may be null).
// InvalidArgument for bad options; NotFound for missing meshes; FailedPrecondition when
// the counts are not reached within max_scans; errors of the pipeline stages.
Result<RangeReport> RunRangeEvaluation(const RangeOptions& options, std::ostream* progress);

// Markdown: the data summary, Tables 1 and 2 beside the paper's figures, Figs. 8 and 9
// as tables, the floor section (FormatFloorMarkdown), the notes.
std::string FormatRangeMarkdown(const RangeReport& report, const RangeOptions& options);

}  // namespace silhouette::eval
