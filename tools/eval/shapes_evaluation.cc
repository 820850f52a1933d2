#include "tools/eval/shapes_evaluation.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <mutex>
#include <ostream>
#include <random>
#include <sstream>

#include "silhouette/descriptors/contour_descriptors.h"
#include "silhouette/descriptors/descriptor_kind.h"
#include "silhouette/descriptors/shape_context.h"
#include "tools/eval/mpeg7_dataset.h"
#include "tools/eval/parallel.h"
#include "tools/eval/progress.h"
#include "tools/eval/shape_retrieval.h"
#include "tools/eval/svm_cross_validation.h"

namespace silhouette::eval {
namespace {

using Clock = std::chrono::steady_clock;
using Contours = std::vector<std::vector<cv::Point2f>>;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// CPU time of the calling thread in microseconds: unlike wall time it does not grow when
// other processes share the cores.
double ThreadCpuMicros() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e6 * static_cast<double>(t.tv_sec) + 1e-3 * static_cast<double>(t.tv_nsec);
}

std::string Format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), fmt, v);
  return buf;
}

std::string Join(const std::vector<std::string>& parts, const std::string& separator) {
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : separator) + p;
  return out;
}

// Keeps the first error reported from any thread.
class FirstError {
 public:
  void Set(const Status& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (status_.ok()) status_ = s;
  }
  Status Get() {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_;
  }

 private:
  std::mutex mutex_;  // guards status_
  Status status_;
};

struct Features {
  Eigen::MatrixXd x;  // one row per shape
  double us_per_contour = 0;
};

// The feature of every contour; Unimplemented as Compute returns it, other errors name
// the file.
Result<Features> ComputeFeatures(const ContourDescriptors& descriptors, DescriptorKind kind,
                                 const Contours& contours, const std::vector<ShapeFile>& files,
                                 int threads) {
  const int n = static_cast<int>(contours.size());
  std::vector<FeatureVector> rows(n);
  std::vector<double> us(n, 0);
  FirstError error;
  ParallelFor(n, threads, [&](int i) {
    const double start = ThreadCpuMicros();
    Result<FeatureVector> x = descriptors.Compute(kind, contours[i]);
    us[i] = ThreadCpuMicros() - start;
    if (!x.ok()) {
      error.Set(x.status().code() == StatusCode::kUnimplemented
                    ? x.status()
                    : x.status().WithPrefix(files[i].path));
      return;
    }
    rows[i] = std::move(*x);
  });
  SILHOUETTE_RETURN_IF_ERROR(error.Get());
  Features out;
  const Eigen::Index d = rows.empty() ? 0 : rows[0].size();
  out.x.resize(n, d);
  for (int i = 0; i < n; ++i) {
    if (rows[i].size() != d || !rows[i].allFinite()) {
      return Status::Internal(files[i].path + ": feature of size " +
                              std::to_string(rows[i].size()) + " or not finite (expected " +
                              std::to_string(d) + ")");
    }
    out.x.row(i) = rows[i].transpose();
  }
  double total = 0;
  for (double t : us) total += t;
  out.us_per_contour = n > 0 ? total / n : 0;
  return out;
}

// Bull's-eye and 1-NN of the rows of `points` (already scaled as they should weigh);
// `per_query` receives each shape's bull's-eye score.
Status FillRetrieval(const Eigen::MatrixXd& points, const std::vector<int>& labels, ShapesRow* row,
                     std::vector<double>* per_query) {
  const QueryDistances d{EuclideanDistances(points), AllQueries(static_cast<int>(labels.size()))};
  SILHOUETTE_ASSIGN_OR_RETURN(*per_query, BullsEyePerQuery(d, labels));
  SILHOUETTE_ASSIGN_OR_RETURN(double nn, LeaveOneOutNearestNeighbour(d, labels));
  row->bulls_eye = 100 * Mean(*per_query).mean;
  row->loo_nn = 100 * nn;
  return Status::Ok();
}

SvmCrossValidationParams SvmParams(const ShapesOptions& options) {
  SvmCrossValidationParams params;
  params.seed = options.seed;
  params.threads = options.threads;
  return params;
}

std::string List(const std::vector<double>& values) {
  std::ostringstream s;
  for (size_t i = 0; i < values.size(); ++i) s << (i ? ", " : "") << values[i];
  return s.str();
}

Status FillSvm(const Eigen::MatrixXd& x, const std::vector<int>& labels,
               const std::vector<double>& weights, const ShapesOptions& options, ShapesRow* row,
               std::string* choice) {
  const SvmCrossValidationParams params = SvmParams(options);
  SILHOUETTE_ASSIGN_OR_RETURN(SvmCrossValidationResult cv,
                              CrossValidatedSvmAccuracy(x, labels, params, weights));
  row->svm = 100 * cv.accuracy;
  // The most frequent (C, gamma scale) over the folds.
  std::map<std::pair<double, double>, int> count;
  for (size_t f = 0; f < cv.chosen_c.size(); ++f) {
    ++count[{cv.chosen_c[f], cv.chosen_gamma_scale[f]}];
  }
  const auto best = std::max_element(
      count.begin(), count.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
  std::ostringstream s;
  s << "C " << best->first.first << ", gamma " << best->first.second << "/dims in " << best->second
    << "/" << cv.chosen_c.size() << " folds";
  *choice = s.str();
  return Status::Ok();
}

// The shape context rows: k queries per class (seeded sample), each against all shapes.
struct ShapeContextRun {
  QueryDistances d;
  double us_per_comparison = 0;
  long comparisons = 0;
  bool full = false;
};

Result<ShapeContextRun> RunShapeContext(const Contours& contours, const ShapeSet& set,
                                        const ShapesOptions& options, Progress* progress) {
  const int n = static_cast<int>(contours.size());
  std::vector<std::vector<int>> members(set.class_names.size());
  for (int i = 0; i < n; ++i) members[set.files[i].label].push_back(i);
  std::mt19937_64 rng(options.seed);
  ShapeContextRun run;
  run.full = true;
  for (std::vector<int>& m : members) {
    std::shuffle(m.begin(), m.end(), rng);
    const int take = std::min<int>(options.shape_context_queries_per_class, m.size());
    run.full = run.full && take == static_cast<int>(m.size());
    run.d.queries.insert(run.d.queries.end(), m.begin(), m.begin() + take);
  }
  std::sort(run.d.queries.begin(), run.d.queries.end());
  const int q = static_cast<int>(run.d.queries.size());
  run.d.distances = Eigen::MatrixXd::Zero(q, n);
  const ShapeContextMatcher matcher(ShapeContextMatcher::Params{});
  std::vector<double> us(q, 0);
  std::atomic<int> done{0};
  FirstError error;
  const Clock::time_point start = Clock::now();
  ParallelFor(q, options.threads, [&](int r) {
    const int a = run.d.queries[r];
    for (int j = 0; j < n; ++j) {
      if (j == a) continue;
      const double t = ThreadCpuMicros();
      Result<double> dist = matcher.Distance(contours[a], contours[j]);
      us[r] += ThreadCpuMicros() - t;
      if (!dist.ok()) {
        error.Set(dist.status().WithPrefix(set.files[a].path + " vs " + set.files[j].path));
        return;
      }
      run.d.distances(r, j) = *dist;
    }
    const int k = ++done;
    const double elapsed = Seconds(start);
    if (k == q || k * 20 / q != (k - 1) * 20 / q) {
      progress->Line("shape context: " + std::to_string(k) + "/" + std::to_string(q) +
                     " queries, " + Format("%.0f", elapsed) + " s, ~" +
                     Format("%.0f", elapsed / k * (q - k)) + " s left");
    }
  });
  SILHOUETTE_RETURN_IF_ERROR(error.Get());
  run.comparisons = static_cast<long>(q) * (n - 1);
  double total = 0;
  for (double t : us) total += t;
  run.us_per_comparison = run.comparisons > 0 ? total / run.comparisons : 0;
  return run;
}

}  // namespace

Result<ShapesReport> RunShapesEvaluation(const ShapesOptions& options, std::ostream* out) {
  if (options.threads < 1) {
    return Status::InvalidArgument("threads: must be >= 1, got " + std::to_string(options.threads));
  }
  if (options.shape_context_queries_per_class < 0) {
    return Status::InvalidArgument("shape-context-queries-per-class: must be >= 0, got " +
                                   std::to_string(options.shape_context_queries_per_class));
  }
  const Clock::time_point start = Clock::now();
  Progress progress(out);
  SILHOUETTE_ASSIGN_OR_RETURN(ShapeSet set, ListShapeSet(options.data_dir, options.max_classes));
  const int n = static_cast<int>(set.files.size());
  std::vector<int> labels(n);
  for (int i = 0; i < n; ++i) labels[i] = set.files[i].label;

  Contours contours(n);
  FirstError load_error;
  ParallelFor(n, options.threads, [&](int i) {
    Result<std::vector<cv::Point2f>> c = ReadShapeContour(set.files[i].path);
    if (!c.ok()) {
      load_error.Set(c.status());
      return;
    }
    contours[i] = std::move(*c);
  });
  SILHOUETTE_RETURN_IF_ERROR(load_error.Get());
  size_t min_points = contours.empty() ? 0 : contours[0].size(), max_points = 0;
  double mean_points = 0;
  for (const std::vector<cv::Point2f>& c : contours) {
    min_points = std::min(min_points, c.size());
    max_points = std::max(max_points, c.size());
    mean_points += static_cast<double>(c.size()) / n;
  }
  progress.Line("read " + std::to_string(n) + " contours of " +
                std::to_string(set.class_names.size()) + " classes in " +
                Format("%.1f", Seconds(start)) + " s");

  ShapesReport report;
  report.shapes = n;
  report.classes = static_cast<int>(set.class_names.size());
  const ContourDescriptors descriptors(ContourDescriptors::Params{});
  SILHOUETTE_RETURN_IF_ERROR(ContourDescriptors::Params{}.Validate());

  // Blocks of the concatenation: each available descriptor's raw kept columns.
  std::vector<Eigen::MatrixXd> blocks;
  std::vector<std::string> unavailable, svm_choices;
  // Each measured feature set's bull's-eye per query, to score it on shape context's
  // query subset too.
  std::vector<std::pair<std::string, std::vector<double>>> per_query;
  for (DescriptorKind kind : AllDescriptors()) {
    ShapesRow row;
    row.name = std::string(DescriptorName(kind));
    if (kind == DescriptorKind::kEigenCss) row.name += " (raw [r~; c])";
    const Clock::time_point t = Clock::now();
    Result<Features> f = ComputeFeatures(descriptors, kind, contours, set.files, options.threads);
    if (!f.ok()) {
      const bool missing = f.status().code() == StatusCode::kUnimplemented;
      row.status = missing ? "unavailable (not in this build)" : "failed: " + f.status().message();
      if (missing) unavailable.emplace_back(DescriptorName(kind));
      progress.Line(std::string(DescriptorName(kind)) + ": " + row.status);
      report.rows.push_back(std::move(row));
      continue;
    }
    const Standardised z = ZScoreColumns(f->x);
    row.dims = std::to_string(f->x.cols());
    if (static_cast<Eigen::Index>(z.kept.size()) != f->x.cols()) {
      row.dims += " (" + std::to_string(z.kept.size()) + " used)";
    }
    row.time = Format("%.1f", f->us_per_contour);
    std::vector<double> scores;
    Status st = FillRetrieval(z.values, labels, &row, &scores);
    std::string choice;
    if (st.ok()) st = FillSvm(f->x, labels, {}, options, &row, &choice);
    if (!st.ok()) {
      row.status = "failed: " + st.message();
    } else {
      svm_choices.push_back(std::string(DescriptorName(kind)) + ": " + choice);
      per_query.emplace_back(DescriptorName(kind), std::move(scores));
      Eigen::MatrixXd kept(n, static_cast<Eigen::Index>(z.kept.size()));
      for (size_t c = 0; c < z.kept.size(); ++c) kept.col(c) = f->x.col(z.kept[c]);
      blocks.push_back(std::move(kept));
    }
    progress.Line(row.name + ": " + (row.status.empty() ? "done" : row.status) + " in " +
                  Format("%.1f", Seconds(t)) + " s");
    report.rows.push_back(std::move(row));
  }

  ShapesRow concat;
  concat.name = "concatenation";
  const Clock::time_point concat_start = Clock::now();
  if (blocks.size() < 2) {
    concat.status =
        "unavailable (needs >= 2 measured descriptors, has " + std::to_string(blocks.size()) + ")";
  } else {
    Eigen::Index d = 0;
    for (const Eigen::MatrixXd& b : blocks) d += b.cols();
    Eigen::MatrixXd raw(n, d), scaled(n, d);
    std::vector<double> weights;
    Eigen::Index at = 0;
    for (const Eigen::MatrixXd& b : blocks) {
      const double w = 1.0 / std::sqrt(static_cast<double>(b.cols()));
      raw.middleCols(at, b.cols()) = b;
      scaled.middleCols(at, b.cols()) = ZScoreColumns(b).values * w;
      weights.insert(weights.end(), b.cols(), w);
      at += b.cols();
    }
    concat.dims = std::to_string(d);
    std::vector<double> scores;
    Status st = FillRetrieval(scaled, labels, &concat, &scores);
    std::string choice;
    if (st.ok()) st = FillSvm(raw, labels, weights, options, &concat, &choice);
    if (!st.ok()) concat.status = "failed: " + st.message();
    if (st.ok()) {
      svm_choices.push_back("concatenation: " + choice);
      per_query.emplace_back("concatenation", std::move(scores));
    }
  }
  progress.Line("concatenation: " + (concat.status.empty() ? "done" : concat.status) + " in " +
                Format("%.1f", Seconds(concat_start)) + " s");
  report.rows.push_back(std::move(concat));
  const double vector_seconds = Seconds(start);

  double sc_seconds = 0;
  if (options.shape_context_queries_per_class > 0) {
    const Clock::time_point t = Clock::now();
    ShapesRow row;
    std::string subset_note;
    row.name = "shape_context (OpenCV)";
    row.dims = "100 points";
    Result<ShapeContextRun> sc = RunShapeContext(contours, set, options, &progress);
    if (!sc.ok()) {
      row.status = "failed: " + sc.status().message();
    } else {
      Result<std::vector<double>> be = BullsEyePerQuery(sc->d, labels);
      Result<std::vector<double>> nn = NearestNeighbourPerQuery(sc->d, labels);
      const std::string queries = std::to_string(sc->d.queries.size()) + " queries";
      if (be.ok() && nn.ok()) {
        const MeanAndError b = Mean(*be), c = Mean(*nn);
        row.bulls_eye = 100 * b.mean;
        row.loo_nn = 100 * c.mean;
        if (!sc->full) {
          // The standard error of a mean over the sampled queries.
          row.bulls_eye_note = "± " + Format("%.2f", 100 * b.standard_error) + ", est., " + queries;
          row.loo_nn_note = "± " + Format("%.2f", 100 * c.standard_error) + ", est., " + queries;
          std::vector<std::string> same;
          for (const auto& [name, scores] : per_query) {
            double sum = 0;
            for (int q : sc->d.queries) sum += scores[q];
            same.push_back(name + " " + Format("%.2f", 100 * sum / sc->d.queries.size()));
          }
          if (!same.empty()) {
            subset_note =
                "The vector descriptors' bull's-eye on the same " + queries +
                " (to judge the subset; full-set figures in the table): " + Join(same, ", ") + ".";
          }
        }
      } else {
        row.status = "failed: " + (be.ok() ? nn.status() : be.status()).message();
      }
      row.time = Format("%.0f", sc->us_per_comparison) + " per comparison";
      report.notes.push_back(
          "shape_context: OpenCV ShapeContextDistanceExtractor through ShapeContextMatcher "
          "(100 points by arc length, 12 x 5 log-polar bins over [1/8, 2] mean distances, "
          "3 iterations, bending energy weight 0.3), d(query, shape). " +
          std::to_string(sc->d.queries.size()) + " queries (" +
          std::to_string(options.shape_context_queries_per_class) + " per class, seed " +
          std::to_string(options.seed) + ") each ranked against all " + std::to_string(n) +
          " shapes: " + std::to_string(sc->comparisons) + " comparisons at " +
          Format("%.0f", sc->us_per_comparison) + " us CPU each. " +
          (sc->full ? "Every shape was a query: exact figures."
                    : "Bull's-eye and 1-NN are estimated on this subset of queries "
                      "(± one standard error over the queries).") +
          " No SVM: shape context gives distances, not feature vectors.");
    }
    if (!subset_note.empty()) report.notes.push_back(subset_note);
    sc_seconds = Seconds(t);
    report.rows.push_back(std::move(row));
  } else {
    report.notes.push_back("shape_context: skipped (--shape-context-queries-per-class 0).");
  }

  const SvmCrossValidationParams svm = SvmParams(options);
  report.notes.insert(
      report.notes.begin(),
      {"Data: " + std::to_string(n) + " shapes, " + std::to_string(report.classes) +
           " classes; contour = the outer border of the largest white region (gray > 127, "
           "OpenCV findContours, every border pixel).",
       "Retrieval (bull's-eye, LOO 1-NN): Euclidean distance after z-scoring every "
       "dimension over the data set (dimensions with zero spread dropped); bull's-eye = "
       "class members (query included) among the 2 x class size nearest, / class size, "
       "averaged over queries (MPEG-7: 20 among 40).",
       "concatenation: every measured descriptor's z-scored block divided by sqrt(its "
       "dimensions), so each descriptor weighs the same.",
       "eigen_css: retrieval and SVM use the raw 200-D [r~; c] vector; the per-class "
       "eigenspace of Stiene 2006 is a classification device and is not used here.",
       std::to_string(svm.folds) + "-fold SVM: stratified folds (seed " + std::to_string(svm.seed) +
           "), C-SVC with RBF kernel (OpenCV ml, one-vs-one), standardised on the training "
           "folds; C in {" +
           List(svm.c_values) + "} and gamma in {" + List(svm.gamma_scales) +
           "} / dims chosen by " + std::to_string(svm.inner_folds) +
           "-fold inner CV on the training folds. Most frequent choice: " +
           (svm_choices.empty() ? std::string("none") : Join(svm_choices, "; ")) + ".",
       "us / contour: mean thread CPU time of one ContourDescriptors::Compute call "
       "(feature extraction only, default Params) on contours of " +
           std::to_string(min_points) + "-" + std::to_string(max_points) + " border pixels (mean " +
           Format("%.0f", mean_points) + ")."});
  if (!unavailable.empty()) {
    report.notes.push_back("Unavailable: " + Join(unavailable, ", ") +
                           " returned Unimplemented (not yet built at the time of the run).");
  }
  report.wall_seconds = Seconds(start);
  report.notes.push_back("Wall time: " + Format("%.1f", report.wall_seconds) + " s on " +
                         std::to_string(options.threads) + " threads (descriptors, retrieval " +
                         "and SVM " + Format("%.1f", vector_seconds) + " s; shape context " +
                         Format("%.1f", sc_seconds) + " s).");
  return report;
}

std::string FormatShapesMarkdown(const ShapesReport& report, const ShapesOptions& options) {
  auto metric = [](double v, const std::string& note) {
    if (v < 0) return std::string("–");
    std::string s = Format("%.2f", v);
    if (!note.empty()) s += " (" + note + ")";
    return s;
  };
  std::ostringstream md;
  md << "## Shape retrieval: MPEG-7 CE-Shape-1\n\n";
  md << report.shapes << " shapes, " << report.classes << " classes, " << options.threads
     << " threads.\n\n";
  md << "| descriptor | dims | bull's-eye % | LOO 1-NN % | 10-fold SVM % | us / contour |\n";
  md << "|---|---:|---:|---:|---:|---:|\n";
  for (const ShapesRow& row : report.rows) {
    const std::string dims = row.dims.empty() ? "–" : row.dims;
    if (!row.status.empty()) {
      md << "| " << row.name << " | " << dims << " | " << row.status << " | – | – | – |\n";
      continue;
    }
    md << "| " << row.name << " | " << dims << " | " << metric(row.bulls_eye, row.bulls_eye_note)
       << " | " << metric(row.loo_nn, row.loo_nn_note) << " | "
       << (row.svm < 0 ? "n/a" : Format("%.2f", row.svm)) << " | "
       << (row.time.empty() ? "–" : row.time) << " |\n";
  }
  md << "| CSS (published; Mokhtarian et al., reported by Latecki et al. 2000) | – | 75.44 | – "
        "| – | – |\n";
  md << "| shape context (published; Belongie et al. 2002) | – | 76.51 | – | – | – |\n";
  md << "| inner-distance shape context (published; Ling & Jacobs 2007) | – | 85.40 | – | – | "
        "– |\n\n";
  for (const std::string& note : report.notes) md << "- " << note << "\n";
  return md.str();
}

}  // namespace silhouette::eval
