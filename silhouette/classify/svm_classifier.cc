#include "silhouette/classify/svm_classifier.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>
#include <random>
#include <string>
#include <utility>

#include "silhouette/classify/cv_folds.h"
#include "silhouette/classify/roc.h"

namespace silhouette {
namespace {

// The score of anything that cannot be scored: "least like the class", never NaN.
constexpr double kNoScore = std::numeric_limits<double>::lowest();
// The node SerializeModel writes the SVM under (Algorithm::save's pattern).
constexpr const char* kModelNode = "opencv_ml_svm";

bool ValidKernel(Kernel k) {
  return k == Kernel::kLinear || k == Kernel::kPolynomial || k == Kernel::kRadial;
}

bool PositiveFinite(double v) { return std::isfinite(v) && v > 0; }

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

struct Setting {
  Kernel kernel;
  double c;
  double gamma;  // absolute; unused by linear
};

std::string Describe(const Setting& s) {
  std::string out = std::string(KernelName(s.kernel)) + " C=" + Num(s.c);
  if (s.kernel != Kernel::kLinear) out += " gamma=" + Num(s.gamma);
  return out;
}

// Every (kernel, C, gamma) of the grid, simplest first: kernels in enum order (linear,
// polynomial, radial), then ascending C, then ascending gamma. Selection keeps the first
// of equal AUCs, which is how ties go to the simpler kernel and the smaller C. The
// default grid is 24 settings, each trained once per fold, then the final model: 900
// examples of 200-D train in ~7 s CPU on one core (bench/svm_train_bench.cc), so the
// full grid runs on all data, no subsampling.
std::vector<Setting> Grid(const SvmClassifier::Params& p, int dim) {
  std::vector<Kernel> kernels = p.kernels;
  std::sort(kernels.begin(), kernels.end());
  kernels.erase(std::unique(kernels.begin(), kernels.end()), kernels.end());
  std::vector<double> cs = p.c_values;
  std::sort(cs.begin(), cs.end());
  cs.erase(std::unique(cs.begin(), cs.end()), cs.end());
  std::vector<double> radial;
  for (double s : p.radial_gamma_scales) radial.push_back(s / dim);
  for (double g : p.radial_gamma_absolute) radial.push_back(g);
  std::sort(radial.begin(), radial.end());
  radial.erase(std::unique(radial.begin(), radial.end()), radial.end());

  std::vector<Setting> grid;
  for (Kernel k : kernels) {
    for (double c : cs) {
      switch (k) {
        case Kernel::kLinear:
          grid.push_back({k, c, 1.0});
          break;
        case Kernel::kPolynomial:  // gamma 1/d keeps (gamma x.x')^2 of order 1
          grid.push_back({k, c, 1.0 / dim});
          break;
        case Kernel::kRadial:
          for (double g : radial) grid.push_back({k, c, g});
          break;
      }
    }
  }
  return grid;
}

cv::Ptr<cv::ml::SVM> MakeSvm(const Setting& s, const SvmClassifier::Params& p) {
  cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
  svm->setType(cv::ml::SVM::C_SVC);
  svm->setC(s.c);
  switch (s.kernel) {
    case Kernel::kLinear:
      svm->setKernel(cv::ml::SVM::LINEAR);
      break;
    case Kernel::kPolynomial:
      svm->setKernel(cv::ml::SVM::POLY);
      svm->setDegree(p.polynomial_degree);
      svm->setCoef0(p.polynomial_coef0);
      svm->setGamma(s.gamma);
      break;
    case Kernel::kRadial:
      svm->setKernel(cv::ml::SVM::RBF);
      svm->setGamma(s.gamma);
      break;
  }
  svm->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS,
                                        p.max_iterations, p.epsilon));
  return svm;
}

// Per-dimension mean and scale (population standard deviation); a dimension of zero
// variance keeps scale 1, so it maps to 0 and is ignored rather than divided by zero.
void Standardiser(const std::vector<FeatureVector>& x, const std::vector<int>& rows,
                  Eigen::VectorXd* mean, Eigen::VectorXd* scale) {
  const Eigen::Index d = x[rows[0]].size();
  *mean = Eigen::VectorXd::Zero(d);
  for (int r : rows) *mean += x[r];
  *mean /= static_cast<double>(rows.size());
  Eigen::VectorXd var = Eigen::VectorXd::Zero(d);
  for (int r : rows) var += (x[r] - *mean).cwiseAbs2();
  var /= static_cast<double>(rows.size());
  *scale = var.cwiseSqrt();
  for (Eigen::Index j = 0; j < d; ++j) {
    const double tiny = 1e-12 * std::max(1.0, std::abs((*mean)(j)));
    if (!((*scale)(j) > tiny)) (*scale)(j) = 1.0;
  }
}

cv::Mat1f Standardised(const std::vector<FeatureVector>& x, const std::vector<int>& rows,
                       const Eigen::VectorXd& mean, const Eigen::VectorXd& scale) {
  cv::Mat1f out(static_cast<int>(rows.size()), static_cast<int>(mean.size()));
  for (size_t i = 0; i < rows.size(); ++i) {
    const FeatureVector& v = x[rows[i]];
    float* dst = out.ptr<float>(static_cast<int>(i));
    for (Eigen::Index j = 0; j < mean.size(); ++j) {
      dst[j] = static_cast<float>((v(j) - mean(j)) / scale(j));
    }
  }
  return out;
}

// OpenCV's raw two-class decision value has a sign tied to its internal class order,
// not to our labels (in 4.6 a positive value votes for the first, i.e. smaller, label,
// so positives come out negative). Rather than rely on that, compare predict()'s label
// with the raw value on the training sample of largest |raw|: +1 when raw > 0 means
// label 1, else -1.
double ScoreSign(const cv::ml::SVM& svm, const cv::Mat1f& samples) {
  cv::Mat raw;
  svm.predict(samples, raw, cv::ml::StatModel::RAW_OUTPUT);
  int best = -1;
  float best_abs = 0;
  for (int i = 0; i < raw.rows; ++i) {
    const float a = std::abs(raw.at<float>(i));
    if (a > best_abs) {
      best_abs = a;
      best = i;
    }
  }
  if (best < 0) return 1.0;  // every value 0: the sign changes nothing
  const float label = svm.predict(samples.row(best));
  const bool positive_label = label > 0.5f;
  return (raw.at<float>(best) > 0) == positive_label ? 1.0 : -1.0;
}

struct Fold {
  cv::Ptr<cv::ml::TrainData> train;
  cv::Mat1f train_samples;
  cv::Mat1f test_samples;
  std::vector<int> test_rows;
};

cv::Ptr<cv::ml::TrainData> MakeTrainData(const cv::Mat1f& samples, const std::vector<int>& labels,
                                         const std::vector<int>& rows) {
  cv::Mat1i responses(static_cast<int>(rows.size()), 1);
  for (size_t i = 0; i < rows.size(); ++i) responses(static_cast<int>(i)) = labels[rows[i]];
  return cv::ml::TrainData::create(samples, cv::ml::ROW_SAMPLE, responses);
}

Status CheckTrainingData(const std::vector<FeatureVector>& features, const std::vector<int>& labels,
                         int* positives, int* negatives) {
  if (features.size() != labels.size()) {
    return Status::InvalidArgument("features/labels: sizes differ (" +
                                   std::to_string(features.size()) + " vs " +
                                   std::to_string(labels.size()) + ")");
  }
  if (features.empty()) return Status::InvalidArgument("features: empty");
  const Eigen::Index d = features[0].size();
  if (d == 0) return Status::InvalidArgument("features[0]: empty vector");
  for (size_t i = 0; i < features.size(); ++i) {
    if (features[i].size() != d) {
      return Status::InvalidArgument("features[" + std::to_string(i) + "]: size " +
                                     std::to_string(features[i].size()) + ", expected " +
                                     std::to_string(d));
    }
    if (!features[i].allFinite()) {
      return Status::InvalidArgument("features[" + std::to_string(i) + "]: not finite");
    }
  }
  SILHOUETTE_RETURN_IF_ERROR(CountBinaryLabels(labels, positives, negatives));
  if (*positives < 2 || *negatives < 2) {
    return Status::InvalidArgument("labels: need at least 2 examples of each class, got " +
                                   std::to_string(*positives) + " positive and " +
                                   std::to_string(*negatives) + " negative");
  }
  return Status::Ok();
}

// The features the SVM sees when fitted on `fit_rows`: `features` itself, or the
// fitted map's output after checking it (one size, finite, one per example).
Result<std::vector<FeatureVector>> MappedFeatures(const std::vector<FeatureVector>& features,
                                                  const SvmClassifier::FittedMap& map,
                                                  const std::vector<int>& fit_rows) {
  if (!map) return features;
  Result<std::vector<FeatureVector>> mapped = map(fit_rows);
  if (!mapped.ok()) return mapped.status().WithPrefix("fitted map");
  if (mapped->size() != features.size()) {
    return Status::InvalidArgument("fitted map: " + std::to_string(mapped->size()) +
                                   " features for " + std::to_string(features.size()) +
                                   " examples");
  }
  const Eigen::Index d = (*mapped)[0].size();
  for (size_t i = 0; i < mapped->size(); ++i) {
    if (d == 0 || (*mapped)[i].size() != d || !(*mapped)[i].allFinite()) {
      return Status::InvalidArgument("fitted map: feature " + std::to_string(i) +
                                     " empty, of another size or not finite");
    }
  }
  return mapped;
}

}  // namespace

const char* KernelName(Kernel k) {
  switch (k) {
    case Kernel::kLinear:
      return "linear";
    case Kernel::kPolynomial:
      return "polynomial";
    case Kernel::kRadial:
      return "radial";
  }
  return "unknown";
}

Status SvmClassifier::Params::Validate() const {
  if (kernels.empty()) return Status::InvalidArgument("svm.kernels: empty");
  bool radial = false;
  for (Kernel k : kernels) {
    if (!ValidKernel(k)) {
      return Status::InvalidArgument("svm.kernels: unknown kernel " +
                                     std::to_string(static_cast<int>(k)));
    }
    radial = radial || k == Kernel::kRadial;
  }
  if (c_values.empty()) return Status::InvalidArgument("svm.c_values: empty");
  for (double c : c_values) {
    if (!PositiveFinite(c)) return Status::InvalidArgument("svm.c_values: must be positive");
  }
  for (double g : radial_gamma_scales) {
    if (!PositiveFinite(g)) {
      return Status::InvalidArgument("svm.radial_gamma_scales: must be positive");
    }
  }
  for (double g : radial_gamma_absolute) {
    if (!PositiveFinite(g)) {
      return Status::InvalidArgument("svm.radial_gamma_absolute: must be positive");
    }
  }
  if (radial && radial_gamma_scales.empty() && radial_gamma_absolute.empty()) {
    return Status::InvalidArgument("svm.radial_gamma_*: the radial kernel needs a gamma");
  }
  if (polynomial_degree < 1 || polynomial_degree > 10) {
    return Status::InvalidArgument("svm.polynomial_degree: must be in [1, 10], got " +
                                   std::to_string(polynomial_degree));
  }
  if (!std::isfinite(polynomial_coef0)) {
    return Status::InvalidArgument("svm.polynomial_coef0: not finite");
  }
  if (cv_folds < 2) {
    return Status::InvalidArgument("svm.cv_folds: must be >= 2, got " + std::to_string(cv_folds));
  }
  if (max_iterations < 1) return Status::InvalidArgument("svm.max_iterations: must be >= 1");
  if (!PositiveFinite(epsilon)) return Status::InvalidArgument("svm.epsilon: must be positive");
  return Status::Ok();
}

Result<SvmClassifier> SvmClassifier::Train(const std::vector<FeatureVector>& features,
                                           const std::vector<int>& labels, const Params& params,
                                           const TrainOptions& options) {
  SILHOUETTE_RETURN_IF_ERROR(params.Validate());
  int positives = 0, negatives = 0;
  SILHOUETTE_RETURN_IF_ERROR(CheckTrainingData(features, labels, &positives, &negatives));
  if (!options.groups.empty() && options.groups.size() != labels.size()) {
    return Status::InvalidArgument("groups: " + std::to_string(options.groups.size()) +
                                   " for " + std::to_string(labels.size()) + " examples");
  }
  const Progress& progress = options.progress;
  const int n = static_cast<int>(features.size());
  std::vector<int> all(n);
  for (int i = 0; i < n; ++i) all[i] = i;
  // The final model's features first: their size sets the grid's gamma scale.
  SILHOUETTE_ASSIGN_OR_RETURN(const std::vector<FeatureVector> final_features,
                              MappedFeatures(features, options.fitted_map, all));
  const int dim = static_cast<int>(final_features[0].size());
  const std::vector<Setting> grid = Grid(params, dim);

  // Grouped folds when the groups allow two or more, else one group per example.
  std::vector<int64_t> groups = options.groups;
  if (!groups.empty() && UsableFolds(labels, groups, params.cv_folds) < 2) groups.clear();
  const int k = UsableFolds(labels, groups, params.cv_folds);
  const std::vector<int> fold_of = StratifiedGroupFolds(labels, groups, k, params.seed);

  try {
    // Folds, each mapped and standardised on its own training part (no peeking at the
    // held-out).
    std::vector<Fold> folds(k);
    for (int f = 0; f < k; ++f) {
      std::vector<int> train_rows;
      for (int i = 0; i < n; ++i) {
        (fold_of[i] == f ? folds[f].test_rows : train_rows).push_back(i);
      }
      SILHOUETTE_ASSIGN_OR_RETURN(const std::vector<FeatureVector> fold_features,
                                  MappedFeatures(features, options.fitted_map, train_rows));
      Eigen::VectorXd mean, scale;
      Standardiser(fold_features, train_rows, &mean, &scale);
      folds[f].train_samples = Standardised(fold_features, train_rows, mean, scale);
      folds[f].test_samples = Standardised(fold_features, folds[f].test_rows, mean, scale);
      folds[f].train = MakeTrainData(folds[f].train_samples, labels, train_rows);
    }

    // Cross-validated scores of every setting; the AUC is of the pooled held-out scores
    // (the threshold is chosen on the same pool, so both see the same numbers).
    const double steps = static_cast<double>(grid.size() + 1);
    int best = -1;
    double best_auc = -1;
    std::vector<double> best_scores;
    std::vector<double> scores(n, 0.0);
    for (size_t g = 0; g < grid.size(); ++g) {
      for (int f = 0; f < k; ++f) {
        cv::Ptr<cv::ml::SVM> svm = MakeSvm(grid[g], params);
        svm->train(folds[f].train);
        const double sign = ScoreSign(*svm, folds[f].train_samples);
        cv::Mat raw;
        svm->predict(folds[f].test_samples, raw, cv::ml::StatModel::RAW_OUTPUT);
        for (int i = 0; i < raw.rows; ++i) {
          const double s = sign * raw.at<float>(i);
          scores[folds[f].test_rows[i]] = std::isfinite(s) ? s : kNoScore;
        }
      }
      Result<RocCurve> roc = ComputeRoc(scores, labels);
      if (!roc.ok()) return roc.status().WithPrefix("svm cross-validation");
      // Strictly better only: equal AUCs keep the earlier, simpler setting.
      if (roc->auc > best_auc + 1e-12) {
        best_auc = roc->auc;
        best = static_cast<int>(g);
        best_scores = scores;
      }
      if (progress) {
        progress((g + 1) / steps, Describe(grid[g]) + ": cv auc " + Num(roc->auc));
      }
    }

    // The final model on all data.
    SvmClassifier out;
    Standardiser(final_features, all, &out.mean_, &out.scale_);
    const cv::Mat1f samples = Standardised(final_features, all, out.mean_, out.scale_);
    cv::Ptr<cv::ml::SVM> svm = MakeSvm(grid[best], params);
    svm->train(MakeTrainData(samples, labels, all));
    out.sign_ = ScoreSign(*svm, samples);
    out.svm_ = svm;

    Result<ThresholdChoice> threshold = BestAccuracyThreshold(best_scores, labels);
    if (!threshold.ok()) return threshold.status().WithPrefix("svm threshold");
    Selection& sel = out.selection_;
    sel.kernel = grid[best].kernel;
    sel.c = grid[best].c;
    sel.gamma = grid[best].gamma;
    if (sel.kernel == Kernel::kPolynomial) {
      sel.degree = params.polynomial_degree;
      sel.coef0 = params.polynomial_coef0;
    }
    sel.cv_auc = best_auc;
    sel.threshold = threshold->threshold;
    sel.cv_accuracy = threshold->accuracy;
    if (options.cv_scores != nullptr) *options.cv_scores = best_scores;
    if (progress) progress(1.0, "final " + Describe(grid[best]) + ": cv auc " + Num(best_auc));
    return out;
  } catch (const cv::Exception& e) {
    return Status::Internal(std::string("svm training (OpenCV): ") + e.what());
  }
}

double SvmClassifier::Score(const FeatureVector& x) const {
  if (svm_ == nullptr || x.size() != mean_.size()) return kNoScore;
  cv::Mat1f row(1, static_cast<int>(x.size()));
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    row(0, static_cast<int>(j)) = static_cast<float>((x(j) - mean_(j)) / scale_(j));
  }
  try {
    const double s = sign_ * svm_->predict(row, cv::noArray(), cv::ml::StatModel::RAW_OUTPUT);
    return std::isfinite(s) ? s : kNoScore;
  } catch (const cv::Exception&) {
    return kNoScore;
  }
}

std::string SvmClassifier::SerializeModel() const {
  if (svm_ == nullptr) return {};
  try {
    cv::FileStorage fs(
        ".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    fs << kModelNode << "{";
    svm_->write(fs);
    fs << "}";
    return fs.releaseAndGetString();
  } catch (const cv::Exception&) {
    return {};
  }
}

Result<SvmClassifier> SvmClassifier::FromParts(const std::string& opencv_model,
                                               Eigen::VectorXd mean, Eigen::VectorXd scale,
                                               double score_sign, const Selection& selection) {
  if (mean.size() == 0 || mean.size() != scale.size()) {
    return Status::InvalidArgument("svm.feature_mean/feature_scale: sizes " +
                                   std::to_string(mean.size()) + " and " +
                                   std::to_string(scale.size()));
  }
  if (!mean.allFinite()) return Status::InvalidArgument("svm.feature_mean: not finite");
  for (Eigen::Index j = 0; j < scale.size(); ++j) {
    if (!PositiveFinite(scale(j))) {
      return Status::InvalidArgument("svm.feature_scale[" + std::to_string(j) +
                                     "]: must be positive");
    }
  }
  if (score_sign != 1.0 && score_sign != -1.0) {
    return Status::InvalidArgument("svm.score_sign: must be +1 or -1, got " + Num(score_sign));
  }
  if (!ValidKernel(selection.kernel)) {
    return Status::InvalidArgument("svm.selection.kernel: unknown value " +
                                   std::to_string(static_cast<int>(selection.kernel)));
  }
  if (!std::isfinite(selection.threshold) || !std::isfinite(selection.cv_auc) ||
      !std::isfinite(selection.cv_accuracy) || !std::isfinite(selection.c) ||
      !std::isfinite(selection.gamma) || !std::isfinite(selection.coef0)) {
    return Status::InvalidArgument("svm.selection: values not finite");
  }
  if (opencv_model.empty()) return Status::InvalidArgument("svm.opencv_model: empty");

  SvmClassifier out;
  try {
    cv::FileStorage fs(opencv_model, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    cv::FileNode node = fs[kModelNode];
    if (node.empty()) node = fs.getFirstTopLevelNode();
    cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
    svm->read(node);
    if (!svm->isTrained()) {
      return Status::InvalidArgument("svm.opencv_model: holds no trained SVM");
    }
    if (svm->getVarCount() != mean.size()) {
      return Status::InvalidArgument("svm.opencv_model: " + std::to_string(svm->getVarCount()) +
                                     " variables, feature_mean has " + std::to_string(mean.size()));
    }
    out.svm_ = svm;
  } catch (const cv::Exception& e) {
    // The text is the caller's stored data, so a parse failure is a bad argument.
    return Status::InvalidArgument(std::string("svm.opencv_model: cannot be read: ") + e.what());
  }
  out.mean_ = std::move(mean);
  out.scale_ = std::move(scale);
  out.sign_ = score_sign;
  out.selection_ = selection;
  return out;
}

}  // namespace silhouette
