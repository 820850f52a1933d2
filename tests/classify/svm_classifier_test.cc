#include "silhouette/classify/svm_classifier.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <thread>

#include "silhouette/classify/roc.h"

namespace silhouette {
namespace {

struct Data {
  std::vector<FeatureVector> x;
  std::vector<int> y;
};

// Gaussian blobs: label 1 around the `positive` centres, 0 around the `negative` ones.
Data Blobs(const std::vector<Eigen::Vector2d>& positive,
           const std::vector<Eigen::Vector2d>& negative, int per_blob, double sigma,
           uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, sigma);
  Data d;
  for (int label : {1, 0}) {
    for (const Eigen::Vector2d& c : label == 1 ? positive : negative) {
      for (int i = 0; i < per_blob; ++i) {
        d.x.push_back(FeatureVector(c + Eigen::Vector2d(g(rng), g(rng))));
        d.y.push_back(label);
      }
    }
  }
  return d;
}

Data Xor(int per_blob, uint64_t seed) {
  return Blobs({{2, 2}, {-2, -2}}, {{2, -2}, {-2, 2}}, per_blob, 0.6, seed);
}

SvmClassifier MustTrain(const Data& d, const SvmClassifier::Params& p = {}) {
  Result<SvmClassifier> svm = SvmClassifier::Train(d.x, d.y, p);
  EXPECT_TRUE(svm.ok()) << svm.status().ToString();
  return std::move(*svm);
}

double HeldOutAuc(const SvmClassifier& svm, const Data& d) {
  std::vector<double> s;
  for (const FeatureVector& x : d.x) s.push_back(svm.Score(x));
  return ComputeRoc(s, d.y)->auc;
}

TEST(SvmClassifierTest, SeparableBlobsPickLinearAndScorePositivesHigh) {
  const Data train = Blobs({{3, 3}}, {{-3, -3}}, 40, 1.0, 1);
  const SvmClassifier svm = MustTrain(train);
  EXPECT_EQ(svm.selection().kernel, Kernel::kLinear);  // all reach AUC 1: the simplest wins
  EXPECT_EQ(svm.selection().c, 0.1);                   // ... with the smallest C
  EXPECT_GE(svm.selection().cv_auc, 0.999);
  EXPECT_GE(svm.selection().cv_accuracy, 0.98);
  EXPECT_EQ(svm.dimension(), 2);

  const Data test = Blobs({{3, 3}}, {{-3, -3}}, 100, 1.0, 2);
  EXPECT_GE(HeldOutAuc(svm, test), 0.999);
  int correct = 0;
  for (size_t i = 0; i < test.x.size(); ++i) correct += svm.Decide(test.x[i]) == (test.y[i] == 1);
  EXPECT_GE(correct, 195);
  EXPECT_GT(svm.Score(Eigen::Vector2d(3, 3)), svm.Score(Eigen::Vector2d(-3, -3)));
}

TEST(SvmClassifierTest, XorNeedsANonLinearKernel) {
  const Data train = Xor(30, 3);
  const SvmClassifier svm = MustTrain(train);
  EXPECT_NE(svm.selection().kernel, Kernel::kLinear);
  EXPECT_GE(svm.selection().cv_auc, 0.95);

  SvmClassifier::Params linear_only;
  linear_only.kernels = {Kernel::kLinear};
  const SvmClassifier linear = MustTrain(train, linear_only);
  EXPECT_EQ(linear.selection().kernel, Kernel::kLinear);
  EXPECT_LE(linear.selection().cv_auc, 0.75);
  EXPECT_GE(svm.selection().cv_auc - linear.selection().cv_auc, 0.25);

  const Data test = Xor(50, 4);
  EXPECT_GE(HeldOutAuc(svm, test), 0.95);
  // (x.x')^2 (the paper's d = 2, coef0 0) separates XOR by the x1 x2 term.
  SvmClassifier::Params poly_only;
  poly_only.kernels = {Kernel::kPolynomial};
  const SvmClassifier poly = MustTrain(train, poly_only);
  EXPECT_GE(poly.selection().cv_auc, 0.95);
  EXPECT_EQ(poly.selection().degree, 2);
  EXPECT_DOUBLE_EQ(poly.selection().gamma, 0.5);  // 1 / dimension
}

TEST(SvmClassifierTest, SerializationRoundTripGivesIdenticalScores) {
  const Data train = Xor(25, 5);
  const Data test = Xor(20, 6);
  for (Kernel k : {Kernel::kLinear, Kernel::kPolynomial, Kernel::kRadial}) {
    SCOPED_TRACE(KernelName(k));
    SvmClassifier::Params p;
    p.kernels = {k};
    const SvmClassifier svm = MustTrain(train, p);
    const std::string model = svm.SerializeModel();
    ASSERT_FALSE(model.empty());
    EXPECT_NE(model.find("opencv_ml_svm"), std::string::npos);
    Result<SvmClassifier> back = SvmClassifier::FromParts(
        model, svm.feature_mean(), svm.feature_scale(), svm.score_sign(), svm.selection());
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    EXPECT_EQ(back->selection().kernel, k);
    for (const FeatureVector& x : test.x) EXPECT_EQ(back->Score(x), svm.Score(x));
    EXPECT_EQ(back->SerializeModel(), model);
  }
}

TEST(SvmClassifierTest, StandardisationSurvivesConstantAndScaledDimensions) {
  Data d = Blobs({{1, 1}}, {{-1, -1}}, 30, 1.0, 7);
  for (FeatureVector& x : d.x) {
    FeatureVector wide(4);
    wide << x(0) * 1e4, x(1) * 1e-4, 5.0, 0.0;  // two constant dimensions
    x = wide;
  }
  const SvmClassifier svm = MustTrain(d);
  EXPECT_EQ(svm.feature_scale()(2), 1.0);
  EXPECT_EQ(svm.feature_scale()(3), 1.0);
  EXPECT_NEAR(svm.feature_scale()(0), 1.4e4, 0.5e4);
  EXPECT_GE(svm.selection().cv_auc, 0.85);
  for (const FeatureVector& x : d.x) EXPECT_TRUE(std::isfinite(svm.Score(x)));
}

TEST(SvmClassifierTest, TrainingIsReproducibleAndReportsProgress) {
  const Data train = Xor(15, 8);
  std::vector<double> fractions;
  auto progress = [&](double f, const std::string& what) {
    fractions.push_back(f);
    EXPECT_FALSE(what.empty());
  };
  SvmClassifier::TrainOptions options;
  options.progress = progress;
  Result<SvmClassifier> a = SvmClassifier::Train(train.x, train.y, {}, options);
  ASSERT_TRUE(a.ok());
  // 4 C x (linear 1 + polynomial 1 + radial 3) settings, then the final model: in 2-D the
  // radial scales give gammas 0.125, 0.5, 2 and the absolute 0.5 is the same setting.
  ASSERT_EQ(fractions.size(), 4u * 5 + 1);
  EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));
  EXPECT_EQ(fractions.back(), 1.0);
  const SvmClassifier b = MustTrain(train);
  EXPECT_EQ(a->selection().kernel, b.selection().kernel);
  EXPECT_EQ(a->selection().cv_auc, b.selection().cv_auc);
  EXPECT_EQ(a->selection().threshold, b.selection().threshold);
  // Another seed deals other folds (the selection may or may not change).
  SvmClassifier::Params other;
  other.seed = 12345;
  EXPECT_TRUE(SvmClassifier::Train(train.x, train.y, other).ok());
}

TEST(SvmClassifierTest, ScoreIsThreadSafe) {
  const Data train = Xor(20, 11);
  SvmClassifier::Params radial;
  radial.kernels = {Kernel::kRadial};
  const SvmClassifier svm = MustTrain(train, radial);
  const Data test = Xor(40, 12);
  std::vector<double> serial;
  for (const FeatureVector& x : test.x) serial.push_back(svm.Score(x));
  std::vector<std::vector<double>> parallel(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int rep = 0; rep < 10; ++rep) {
        for (const FeatureVector& x : test.x) parallel[t].push_back(svm.Score(x));
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (const std::vector<double>& p : parallel) {
    ASSERT_EQ(p.size(), 10 * serial.size());
    for (size_t i = 0; i < p.size(); ++i) EXPECT_EQ(p[i], serial[i % serial.size()]);
  }
}

TEST(SvmClassifierTest, BadInputsAreInvalidArguments) {
  const Data d = Blobs({{1, 1}}, {{-1, -1}}, 5, 1.0, 9);
  auto code = [](const std::vector<FeatureVector>& x, const std::vector<int>& y,
                 const SvmClassifier::Params& p = {}) {
    return SvmClassifier::Train(x, y, p).status().code();
  };
  const StatusCode kBad = StatusCode::kInvalidArgument;
  EXPECT_EQ(code(d.x, std::vector<int>(d.y.begin(), d.y.end() - 1)), kBad);  // sizes differ
  EXPECT_EQ(code({}, {}), kBad);
  auto nan = d.x;
  nan[3](1) = std::nan("");
  EXPECT_EQ(code(nan, d.y), kBad);
  auto ragged = d.x;
  ragged[4] = FeatureVector::Zero(3);
  EXPECT_EQ(code(ragged, d.y), kBad);
  EXPECT_EQ(code(d.x, std::vector<int>(d.y.size(), 1)), kBad);  // single class
  std::vector<int> one_positive(d.y.size(), 0);
  one_positive[0] = 1;
  EXPECT_EQ(code(d.x, one_positive), kBad);
  auto three = d.y;
  three[0] = 3;
  EXPECT_EQ(code(d.x, three), kBad);
  for (auto mutate : std::vector<void (*)(SvmClassifier::Params&)>{
           [](SvmClassifier::Params& p) { p.kernels.clear(); },
           [](SvmClassifier::Params& p) {
             p.c_values = {1, 0};
           },
           [](SvmClassifier::Params& p) { p.cv_folds = 1; },
           [](SvmClassifier::Params& p) { p.radial_gamma_scales = {-1}; },
           [](SvmClassifier::Params& p) { p.polynomial_degree = 0; },
           [](SvmClassifier::Params& p) { p.epsilon = 0; },
           [](SvmClassifier::Params& p) { p.kernels = {static_cast<Kernel>(9)}; }}) {
    SvmClassifier::Params p;
    mutate(p);
    EXPECT_EQ(p.Validate().code(), kBad);
    EXPECT_EQ(code(d.x, d.y, p), kBad);
  }
}

TEST(SvmClassifierTest, ScoreAndFromPartsNeverCrashOnBadInput) {
  const Data d = Blobs({{1, 1}}, {{-1, -1}}, 10, 1.0, 10);
  const SvmClassifier svm = MustTrain(d);
  const double lowest = std::numeric_limits<double>::lowest();
  EXPECT_EQ(svm.Score(FeatureVector::Zero(3)), lowest);
  EXPECT_FALSE(svm.Decide(FeatureVector::Zero(5)));
  const std::string model = svm.SerializeModel();
  const auto& m = svm.feature_mean();
  const auto& s = svm.feature_scale();
  const double sign = svm.score_sign();
  const auto sel = svm.selection();
  EXPECT_EQ(SvmClassifier::FromParts("not: [a model", m, s, sign, sel).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(SvmClassifier::FromParts("", m, s, sign, sel).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_FALSE(
      SvmClassifier::FromParts(model, FeatureVector::Zero(3), FeatureVector::Ones(3), sign, sel)
          .ok());  // 2 variables in the model
  EXPECT_FALSE(SvmClassifier::FromParts(model, m, -s, sign, sel).ok());
  EXPECT_FALSE(SvmClassifier::FromParts(model, m, s, 0.0, sel).ok());
  auto bad_sel = sel;
  bad_sel.threshold = std::nan("");
  EXPECT_FALSE(SvmClassifier::FromParts(model, m, s, sign, bad_sel).ok());
}

// Scans of pure noise with a random label each, seen in three near-identical views:
// cross-validation that splits a scan's views across folds recognises the copies and
// reports a high AUC; grouped by scan it sees noise, as a new scan would be.
TEST(SvmClassifierTest, GroupedFoldsKeepNearCopiesOutOfTheirOwnCrossValidation) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<FeatureVector> x;
  std::vector<int> y;
  std::vector<int64_t> groups;
  for (int scan = 0; scan < 40; ++scan) {
    const FeatureVector base = FeatureVector::NullaryExpr(8, [&](Eigen::Index) { return g(rng); });
    const int label = scan % 2;
    for (int view = 0; view < 3; ++view) {
      x.push_back(base + 0.01 * FeatureVector::NullaryExpr(8, [&](Eigen::Index) { return g(rng); }));
      y.push_back(label);
      groups.push_back(scan);
    }
  }
  SvmClassifier::Params p;
  p.kernels = {Kernel::kRadial};
  Result<SvmClassifier> mixed = SvmClassifier::Train(x, y, p);
  ASSERT_TRUE(mixed.ok()) << mixed.status().ToString();
  SvmClassifier::TrainOptions options;
  options.groups = groups;
  Result<SvmClassifier> grouped = SvmClassifier::Train(x, y, p, options);
  ASSERT_TRUE(grouped.ok()) << grouped.status().ToString();
  EXPECT_GT(mixed->selection().cv_auc, 0.95);
  EXPECT_LT(grouped->selection().cv_auc, 0.8);

  options.groups.pop_back();
  EXPECT_EQ(SvmClassifier::Train(x, y, p, options).status().code(), StatusCode::kInvalidArgument);
}

// The fitted map is fitted once per fold on that fold's training rows, then on all
// rows; the model scores the all-rows map's output.
TEST(SvmClassifierTest, FittedMapSeesOnlyEachFoldsTrainingRows) {
  const Data train = Blobs({{3, 3}}, {{-3, -3}}, 20, 1.0, 4);
  const int n = static_cast<int>(train.x.size());
  std::vector<std::vector<int>> calls;
  SvmClassifier::TrainOptions options;
  // A map that appends the mean of the fit rows' first coordinate: it depends on them.
  options.fitted_map = [&](const std::vector<int>& rows) -> Result<std::vector<FeatureVector>> {
    calls.push_back(rows);
    double mean = 0;
    for (int r : rows) mean += train.x[r](0);
    mean /= rows.size();
    std::vector<FeatureVector> out;
    for (const FeatureVector& v : train.x) {
      FeatureVector m(3);
      m << v(0) - mean, v(1), 1.0;
      out.push_back(m);
    }
    return out;
  };
  SvmClassifier::Params p;
  p.cv_folds = 4;
  Result<SvmClassifier> svm = SvmClassifier::Train(train.x, train.y, p, options);
  ASSERT_TRUE(svm.ok()) << svm.status().ToString();
  EXPECT_EQ(svm->dimension(), 3);
  ASSERT_EQ(calls.size(), 5u);  // all rows, then one call per fold
  EXPECT_EQ(static_cast<int>(calls[0].size()), n);
  std::vector<int> held_out(n, 0);
  for (size_t c = 1; c < calls.size(); ++c) {
    std::vector<bool> in(n, false);
    for (int r : calls[c]) in[r] = true;
    for (int i = 0; i < n; ++i) held_out[i] += !in[i];
  }
  for (int i = 0; i < n; ++i) EXPECT_EQ(held_out[i], 1) << "row " << i;  // one fold each

  // A failing or malformed map is an error, not a crash.
  options.fitted_map = [](const std::vector<int>&) -> Result<std::vector<FeatureVector>> {
    return Status::FailedPrecondition("no fit");
  };
  EXPECT_EQ(SvmClassifier::Train(train.x, train.y, p, options).status().code(),
            StatusCode::kFailedPrecondition);
  options.fitted_map = [&](const std::vector<int>&) -> Result<std::vector<FeatureVector>> {
    return std::vector<FeatureVector>(n - 1, FeatureVector::Ones(2));
  };
  EXPECT_EQ(SvmClassifier::Train(train.x, train.y, p, options).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace silhouette
