#include "tools/eval/range_evaluation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <ostream>

#include "silhouette/classify/class_trainer.h"
#include "silhouette/classify/combination.h"
#include "silhouette/classify/roc.h"
#include "silhouette/descriptors/contour_descriptors.h"
#include "silhouette/detect/detector.h"
#include "silhouette/detect/example_labeller.h"
#include "silhouette/detect/segmenter.h"
#include "tools/eval/parallel.h"
#include "tools/eval/progress.h"
#include "tools/eval/range_detection.h"
#include "tools/eval/range_examples.h"
#include "tools/eval/roc_plot.h"

namespace silhouette::eval {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// Training of one (descriptor, kernel) pair on the collected examples.
Result<DescriptorModel> TrainOne(DescriptorKind kind, std::optional<Kernel> kernel,
                                 int max_basis_vectors, const std::vector<Example>& train) {
  ClassTrainer::Params params;
  if (kernel) params.svm.kernels = {*kernel};
  params.eigenspace.max_basis_vectors = max_basis_vectors;
  std::vector<FeatureVector> pos, neg;
  ClassTrainer::Groups groups;  // by scan, as the service groups by example
  for (const Example& e : train) {
    auto it = e.features.find(kind);
    if (it == e.features.end()) continue;
    (e.positive ? pos : neg).push_back(it->second);
    (e.positive ? groups.positives : groups.negatives).push_back(e.scan);
  }
  return ClassTrainer(params).Train(kind, pos, neg, groups);
}

// Test scores of one model; contours without the feature get the lowest score.
std::vector<double> ScoreTest(const DescriptorModel& model, const std::vector<Example>& test,
                              int* degenerate) {
  std::vector<std::optional<double>> raw(test.size());
  for (size_t i = 0; i < test.size(); ++i) {
    auto it = test[i].features.find(model.kind);
    if (it != test[i].features.end()) raw[i] = model.Score(it->second);
  }
  return FillLowest(raw, degenerate);
}

Status FillKernelRow(KernelRow& row, std::vector<double> scores, const std::vector<int>& labels,
                     const std::vector<uint8_t>& fragment) {
  SILHOUETTE_ASSIGN_OR_RETURN(const ScoreMetrics metrics,
                              EvaluateScores(scores, labels, row.threshold));
  row.test_accuracy = metrics.accuracy;
  row.test_auc = metrics.auc;
  std::vector<double> whole_scores;
  std::vector<int> whole_labels;
  for (size_t i = 0; i < scores.size(); ++i) {
    if (fragment[i]) continue;
    whole_scores.push_back(scores[i]);
    whole_labels.push_back(labels[i]);
  }
  Result<ScoreMetrics> whole = EvaluateScores(whole_scores, whole_labels, row.threshold);
  row.test_auc_whole = whole.ok() ? whole->auc : 0;
  row.test_scores = std::move(scores);
  return Status::Ok();
}

Status WritePlots(const RangeReport& report, const RangeOptions& options) {
  std::error_code ec;
  std::filesystem::create_directories(options.plot_dir, ec);
  if (ec) return Status::Internal("cannot create " + options.plot_dir + ": " + ec.message());
  const std::string dir = options.plot_dir + "/";
  std::vector<PlotSeries> roc;
  for (const KernelRow& row : report.rows) {
    if (!row.cv_choice && !row.combination) continue;
    Result<RocCurve> curve = ComputeRoc(row.test_scores, report.test_labels);
    if (!curve.ok()) continue;
    PlotSeries s;
    s.name = (row.combination ? row.combination_name : std::string(DescriptorName(row.kind))) +
             " (" + std::to_string(curve->auc).substr(0, 5) + ")";
    for (const RocPoint& p : curve->points) s.points.emplace_back(p.fp_rate, p.tp_rate);
    roc.push_back(std::move(s));
  }
  PlotSpec spec;
  spec.title = "ROC on the test set (person; CV-chosen kernels)";
  spec.x_label = "false positive rate";
  spec.y_label = "true positive rate";
  spec.diagonal = true;
  SILHOUETTE_RETURN_IF_ERROR(WritePlot(dir + "range_roc.png", spec, roc));
  // A zoom on the top-left corner, where the good descriptors differ.
  spec.title = "ROC on the test set, zoom";
  spec.x_max = 0.2;
  spec.y_min = 0.8;
  spec.diagonal = false;
  SILHOUETTE_RETURN_IF_ERROR(WritePlot(dir + "range_roc_zoom.png", spec, roc));
  if (!report.basis_auc.empty()) {
    PlotSeries s{"eigen_css", {}};
    double lo = 1;
    for (auto [n, auc] : report.basis_auc) {
      s.points.emplace_back(n, auc);
      lo = std::min(lo, auc);
    }
    PlotSpec f8;
    f8.title = "Fig. 8: test AUC against Eigen-CSS basis vectors";
    f8.x_label = "basis vectors";
    f8.y_label = "AUC";
    f8.log_x = true;
    f8.x_min = 1;
    f8.x_max = std::max(2, report.basis_auc.back().first);
    f8.y_min = std::floor(lo * 10) / 10;
    f8.y_max = 1;
    if (!(f8.y_min < f8.y_max)) f8.y_min = 0;
    SILHOUETTE_RETURN_IF_ERROR(WritePlot(dir + "range_fig8_basis.png", f8, {s}));
  }
  if (!report.occlusion.empty()) {
    for (bool below : {true, false}) {
      std::vector<PlotSeries> series;
      for (const OcclusionRow& row : report.occlusion) {
        PlotSeries s{row.name, {}};
        const std::vector<double>& v = below ? row.below : row.above;
        for (size_t i = 0; i < v.size(); ++i) s.points.emplace_back(options.cut_fractions[i], v[i]);
        series.push_back(std::move(s));
      }
      PlotSpec f9;
      f9.title =
          std::string("Fig. 9: recognised with the person cut from ") + (below ? "below" : "above");
      f9.x_label = "fraction cut away";
      f9.y_label = "scans recognised";
      f9.x_max = 1;
      SILHOUETTE_RETURN_IF_ERROR(
          WritePlot(dir + (below ? "range_fig9_below.png" : "range_fig9_above.png"), f9, series));
    }
  }
  return Status::Ok();
}

}  // namespace

Status RangeOptions::Validate() const {
  SILHOUETTE_RETURN_IF_ERROR(scenes.Validate().WithPrefix("scenes"));
  auto positive = [](int v, const char* name) {
    return v >= 1 ? Status::Ok()
                  : Status::InvalidArgument(std::string(name) + ": must be >= 1, got " +
                                            std::to_string(v));
  };
  SILHOUETTE_RETURN_IF_ERROR(positive(train_positives, "train_positives"));
  SILHOUETTE_RETURN_IF_ERROR(positive(train_negatives, "train_negatives"));
  SILHOUETTE_RETURN_IF_ERROR(positive(test_positives, "test_positives"));
  SILHOUETTE_RETURN_IF_ERROR(positive(test_negatives, "test_negatives"));
  SILHOUETTE_RETURN_IF_ERROR(positive(max_scans, "max_scans"));
  if (detection_scans < 0) {
    return Status::InvalidArgument("detection_scans: must be >= 0 (0: the protocol's), got " +
                                   std::to_string(detection_scans));
  }
  if (train_scans < 0) {
    return Status::InvalidArgument("train_scans: must be >= 0 (0: by contour counts), got " +
                                   std::to_string(train_scans));
  }
  SILHOUETTE_RETURN_IF_ERROR(positive(floor_scans_per_shape, "floor_scans_per_shape"));
  SILHOUETTE_RETURN_IF_ERROR(positive(threads, "threads"));
  for (size_t i = 0; i < basis_sizes.size(); ++i) {
    if (basis_sizes[i] < 1) {
      return Status::InvalidArgument("basis_sizes[" + std::to_string(i) + "]: must be >= 1");
    }
  }
  for (size_t i = 0; i < cut_fractions.size(); ++i) {
    if (!(cut_fractions[i] >= 0 && cut_fractions[i] < 1) ||
        (i > 0 && !(cut_fractions[i] > cut_fractions[i - 1]))) {
      return Status::InvalidArgument("cut_fractions[" + std::to_string(i) +
                                     "]: must rise within [0, 1)");
    }
  }
  if (data_dir.empty()) return Status::InvalidArgument("data_dir: must be set");
  return Status::Ok();
}

int DetectionScans(const RangeOptions& options) {
  if (options.detection_scans > 0) return options.detection_scans;
  return options.scenes.protocol == Protocol::kWild ? 40 : 30;
}

Result<RangeReport> RunRangeEvaluation(const RangeOptions& options, std::ostream* progress_out) {
  SILHOUETTE_RETURN_IF_ERROR(options.Validate());
  const Clock::time_point start = Clock::now();
  Progress progress(progress_out);
  SILHOUETTE_ASSIGN_OR_RETURN(const sim::MeshCatalog catalog,
                              sim::MeshCatalog::LoadSharedData(options.data_dir));
  const std::vector<DescriptorKind> kinds = AllDescriptors();
  const ContourDescriptors descriptors((ContourDescriptors::Params()));
  RangeReport report;
  FeatureCost cost;

  // ---- Data (sec. 5) ----
  ExampleCollector::Params train_params;
  train_params.train = true;
  train_params.positives = options.train_positives;
  train_params.negatives = options.train_negatives;
  ExampleCollector::Params test_params = train_params;
  test_params.train = false;
  test_params.positives = options.test_positives;
  test_params.negatives = options.test_negatives;
  for (ExampleCollector::Params* p : {&train_params, &test_params}) {
    p->scenes = options.scenes;
    p->max_scans = options.max_scans;
    p->threads = options.threads;
    p->seed = options.seed;
  }
  train_params.scans = options.train_scans;
  SILHOUETTE_ASSIGN_OR_RETURN(
      const CollectedExamples train,
      CollectExamples(catalog, descriptors, train_params, &cost,
                      [&](const std::string& s) { progress.Line("train: " + s); }));
  SILHOUETTE_ASSIGN_OR_RETURN(
      const CollectedExamples test,
      CollectExamples(catalog, descriptors, test_params, &cost,
                      [&](const std::string& s) { progress.Line("test: " + s); }));
  report.train_scans = train.scans;
  report.test_scans = test.scans;
  report.train_positives = train.positives;
  report.train_negatives = train.negatives;
  report.test_positives = test.positives;
  report.test_negatives = test.negatives;
  report.test_fragment_positives = test.fragment_positives;
  report.scan_ms = (train.capture_ms + test.capture_ms) / std::max(1, train.scans + test.scans);
  for (const Example& e : test.examples) {
    report.test_labels.push_back(e.positive ? 1 : 0);
    report.test_fragment.push_back(e.positive && e.coverage < kFragmentCoverage);
  }

  // ---- Table 1: every descriptor with every kernel ----
  const std::vector<Kernel> kernels = {Kernel::kLinear, Kernel::kPolynomial, Kernel::kRadial};
  const int jobs = static_cast<int>(kinds.size() * kernels.size());
  std::vector<Result<DescriptorModel>> models(jobs, Status::Internal("not trained"));
  progress.Line("training " + std::to_string(jobs) + " (descriptor, kernel) models");
  ParallelFor(jobs, options.threads, [&](int j) {
    const DescriptorKind kind = kinds[j / kernels.size()];
    const Kernel kernel = kernels[j % kernels.size()];
    models[j] = TrainOne(kind, kernel, 0, train.examples);
    progress.Line(std::string("  ") + std::string(DescriptorName(kind)) + " " + KernelName(kernel) +
                  (models[j].ok() ? " cv auc " + std::to_string(models[j]->svm.selection().cv_auc)
                                  : " failed: " + models[j].status().ToString()));
  });
  auto combined = std::make_shared<ClassModel>();
  combined->class_name = "person";
  combined->class_id = 1;
  combined->version = 1;
  for (size_t k = 0; k < kinds.size(); ++k) {
    int best = -1;
    for (size_t q = 0; q < kernels.size(); ++q) {
      const int j = static_cast<int>(k * kernels.size() + q);
      if (!models[j].ok())
        return models[j].status().WithPrefix(std::string(DescriptorName(kinds[k])));
      if (best < 0 || models[j]->svm.selection().cv_auc > models[best]->svm.selection().cv_auc) {
        best = j;
      }
    }
    for (size_t q = 0; q < kernels.size(); ++q) {
      const int j = static_cast<int>(k * kernels.size() + q);
      const DescriptorModel& m = *models[j];
      KernelRow row;
      row.kind = kinds[k];
      row.kernel = kernels[q];
      row.cv_choice = j == best;
      row.cv_auc = m.svm.selection().cv_auc;
      row.threshold = m.svm.selection().threshold;
      row.ms_per_contour = cost.MsPerContour(kinds[k]);
      SILHOUETTE_RETURN_IF_ERROR(FillKernelRow(row,
                                               ScoreTest(m, test.examples, &row.test_degenerate),
                                               report.test_labels, report.test_fragment));
      report.rows.push_back(std::move(row));
    }
    combined->descriptors.push_back(*models[best]);
  }
  for (bool all : {true, false}) {
    KernelRow row;
    row.combination = true;
    row.combination_name = all ? "combined c7" : "c7 without eigen_css";
    const std::vector<DescriptorKind> wanted =
        all ? std::vector<DescriptorKind>{} : WithoutEigenCss(*combined);
    for (DescriptorKind kind : kinds) {
      if (all || kind != DescriptorKind::kEigenCss) row.ms_per_contour += cost.MsPerContour(kind);
    }
    std::vector<std::optional<double>> raw(test.examples.size());
    for (size_t i = 0; i < test.examples.size(); ++i) {
      const std::optional<CombinedVote> vote =
          CombineVotes(*combined, wanted, test.examples[i].features);
      if (vote) raw[i] = vote->margin();
    }
    SILHOUETTE_RETURN_IF_ERROR(FillKernelRow(row, FillLowest(raw, &row.test_degenerate),
                                             report.test_labels, report.test_fragment));
    report.rows.push_back(std::move(row));
  }

  // ---- Table 2 and Fig. 9: detection scans ----
  if (options.run_detection || options.run_occlusion) {
    DetectionSetup setup;
    setup.model = combined;
    setup.scenes = options.scenes;
    setup.seed = options.seed;
    setup.first_index = kDetectionScanOffset;
    setup.scans = DetectionScans(options);
    setup.threads = options.threads;
    setup.cut_fractions = options.run_occlusion ? options.cut_fractions : std::vector<double>{};
    progress.Line("detection: " + std::to_string(setup.scans) + " test scans");
    SILHOUETTE_RETURN_IF_ERROR(RunDetectionScans(catalog, descriptors, setup, &report,
                                                 [&](const std::string& s) { progress.Line(s); }));
    if (!options.run_detection) {
      report.detections.clear();
      report.missed.clear();
    }
  }

  // ---- Fig. 8: Eigen-CSS basis size ----
  if (options.run_basis_sweep) {
    std::vector<std::pair<int, double>> sweep(options.basis_sizes.size());
    std::vector<Status> failed(options.basis_sizes.size());
    ParallelFor(static_cast<int>(sweep.size()), options.threads, [&](int i) {
      const int n = options.basis_sizes[i];
      Result<DescriptorModel> m =
          TrainOne(DescriptorKind::kEigenCss, std::nullopt, n, train.examples);
      if (!m.ok()) {
        failed[i] = m.status();
        return;
      }
      int degenerate = 0;
      Result<RocCurve> roc =
          ComputeRoc(ScoreTest(*m, test.examples, &degenerate), report.test_labels);
      sweep[i] = {n, roc.ok() ? roc->auc : 0};
      progress.Line("  eigen_css basis " + std::to_string(n) + ": test auc " +
                    std::to_string(sweep[i].second) + " (" + KernelName(m->svm.selection().kernel) +
                    ", " + std::to_string(m->eigenspace->basis_size()) + " vectors)");
    });
    for (const Status& s : failed) SILHOUETTE_RETURN_IF_ERROR(s);
    report.basis_auc = std::move(sweep);
  }

  // ---- Floor labelling against ground truth ----
  if (options.run_floor && options.scenes.sensor != Sensor::k3dls) {
    report.notes.push_back(
        "Floor section left out: it measures the 3DLS's scans (the lidar's floor labelling is "
        "the SemanticKITTI row of a 3DLS run).");
  } else if (options.run_floor) {
    FloorEvalOptions floor;
    floor.data_dir = options.data_dir;
    floor.scans_per_shape = options.floor_scans_per_shape;
    floor.points_per_line = options.scenes.points_per_line;
    floor.lines = options.scenes.lines;
    floor.objects = options.scenes.objects;
    floor.threads = options.threads;
    floor.seed = options.seed;
    SILHOUETTE_ASSIGN_OR_RETURN(
        report.floor,
        RunFloorEvaluation(catalog, floor, [&](const std::string& s) { progress.Line(s); }));
  }

  report.notes.push_back("Feature times are thread CPU time per contour (mean over all " +
                         std::to_string(cost.Contours()) + " contours of training and test).");
  report.wall_seconds = Seconds(start);
  if (!options.plot_dir.empty()) SILHOUETTE_RETURN_IF_ERROR(WritePlots(report, options));
  return report;
}

}  // namespace silhouette::eval
