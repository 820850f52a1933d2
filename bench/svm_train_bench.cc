// SVM training with the full cross-validated grid at the paper's training-set size
// (Stiene 2006 sec. 5: 200 positive + 700 negative examples, 200-D Eigen-CSS features).
// Two data sets: overlapping Gaussian classes in 200-D (a hard case for the solver), and
// the whole ClassTrainer on Eigen-CSS features of synthetic pixel contours.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "silhouette/classify/class_trainer.h"
#include "silhouette/classify/svm_classifier.h"
#include "silhouette/descriptors/eigen_css.h"

namespace silhouette {
namespace {

void BM_SvmTrainGaussian900x200(benchmark::State& state) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<FeatureVector> x;
  std::vector<int> y;
  for (int i = 0; i < 900; ++i) {
    const int label = i < 200 ? 1 : 0;
    FeatureVector v(200);
    for (int j = 0; j < 200; ++j) v(j) = g(rng) * (1 + j % 7) + (label ? 0.15 * (j % 5) : 0.0);
    x.push_back(v);
    y.push_back(label);
  }
  double auc = 0;
  for (auto _ : state) {
    Result<SvmClassifier> svm = SvmClassifier::Train(x, y, {});
    if (!svm.ok()) {
      state.SkipWithError(svm.status().ToString().c_str());
      return;
    }
    auc = svm->selection().cv_auc;
  }
  state.counters["cv_auc"] = auc;
}
BENCHMARK(BM_SvmTrainGaussian900x200)->Unit(benchmark::kSecond)->Iterations(1);

// A closed pixel contour of r(t) = 40 (1 + a cos(arms t)) with radial noise.
std::vector<cv::Point2f> NoisyStar(int arms, double a, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.5);
  std::uniform_real_distribution<double> phase(0.0, 2 * std::numbers::pi);
  const double p = phase(rng);
  std::vector<cv::Point> poly;
  for (int i = 0; i < 240; ++i) {
    const double t = 2 * std::numbers::pi * i / 240;
    const double r = 40 * (1 + a * std::cos(arms * t + p)) + g(rng);
    poly.emplace_back(static_cast<int>(std::lround(100 + r * std::cos(t))),
                      static_cast<int>(std::lround(100 + r * std::sin(t))));
  }
  cv::Mat1b mask = cv::Mat1b::zeros(200, 200);
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255));
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  size_t best = 0;
  for (size_t i = 0; i < contours.size(); ++i) {
    if (contours[i].size() > contours[best].size()) best = i;
  }
  return std::vector<cv::Point2f>(contours[best].begin(), contours[best].end());
}

void BM_ClassTrainerEigenCss200Plus700(benchmark::State& state) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const EigenCssDescriptor d({});
  std::vector<FeatureVector> positives, negatives;
  while (positives.size() < 200) {
    Result<FeatureVector> x = d.Compute(NoisyStar(5, 0.15 + 0.25 * u(rng), rng));
    if (x.ok()) positives.push_back(*x);
  }
  while (negatives.size() < 700) {
    const int arms = 2 + static_cast<int>(negatives.size() % 7);  // 2..8 arms, 5 included
    Result<FeatureVector> x = d.Compute(NoisyStar(arms, 0.05 + 0.3 * u(rng), rng));
    if (x.ok()) negatives.push_back(*x);
  }
  double auc = 0;
  for (auto _ : state) {
    Result<DescriptorModel> m =
        ClassTrainer({}).Train(DescriptorKind::kEigenCss, positives, negatives);
    if (!m.ok()) {
      state.SkipWithError(m.status().ToString().c_str());
      return;
    }
    auc = m->svm.selection().cv_auc;
  }
  state.counters["cv_auc"] = auc;
}
BENCHMARK(BM_ClassTrainerEigenCss200Plus700)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace silhouette

BENCHMARK_MAIN();
