#include "silhouette/classify/class_trainer.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "silhouette/classify/class_model.h"
#include "silhouette/classify/roc.h"
#include "silhouette/descriptors/eigen_css.h"
#include "tests/descriptors/test_shapes.h"

namespace silhouette {
namespace {

using testing::Ellipse;
using testing::Rasterised;
using testing::Star;
using testing::Transformed;

// Pixel contours of noisy 5-arm stars (the class) and of noisy ellipses and 4- and 6-arm
// stars (the rest), each at a random rotation, size and start point.
struct ContourSets {
  std::vector<FeatureVector> positives;
  std::vector<FeatureVector> negatives;
};

ContourSets MakeSets(int positives, int negatives, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  EigenCssDescriptor d({});
  auto feature = [&](std::vector<cv::Point2f> c) {
    c = Transformed(c, 360 * uni(rng), 1.0, {0, 0});
    std::vector<cv::Point2f> px = Rasterised(c, 0.6 + 0.8 * uni(rng));
    std::rotate(px.begin(), px.begin() + static_cast<long>(uni(rng) * (px.size() - 1)), px.end());
    Result<FeatureVector> x = d.Compute(px);
    EXPECT_TRUE(x.ok()) << x.status().ToString();
    return x.ok() ? *x : FeatureVector::Zero(d.dimension());
  };
  ContourSets s;
  for (int i = 0; i < positives; ++i) {
    s.positives.push_back(feature(Star(5, 0.2 + 0.2 * uni(rng), 360, 50, 1.5, &rng)));
  }
  for (int i = 0; i < negatives; ++i) {
    switch (i % 3) {
      case 0:
        s.negatives.push_back(feature(Ellipse(50, 20 + 30 * uni(rng), 360, 1.5, &rng)));
        break;
      case 1:
        s.negatives.push_back(feature(Star(4, 0.2 + 0.2 * uni(rng), 360, 50, 1.5, &rng)));
        break;
      default:
        s.negatives.push_back(feature(Star(6, 0.15 + 0.2 * uni(rng), 360, 50, 1.5, &rng)));
        break;
    }
  }
  return s;
}

double HeldOutAuc(const DescriptorModel& m, const ContourSets& s) {
  std::vector<double> scores;
  std::vector<int> labels;
  for (const FeatureVector& x : s.positives) {
    scores.push_back(m.Score(x));
    labels.push_back(1);
  }
  for (const FeatureVector& x : s.negatives) {
    scores.push_back(m.Score(x));
    labels.push_back(0);
  }
  return ComputeRoc(scores, labels)->auc;
}

TEST(ClassTrainerTest, StarsAgainstEllipsesAndOtherStarsEndToEnd) {
  const ContourSets train = MakeSets(40, 90, 1);
  const ContourSets test = MakeSets(30, 60, 2);
  for (auto centring :
       {EigenCssSpace::Centring::kPerVectorMean, EigenCssSpace::Centring::kClassMean}) {
    ClassTrainer::Params p;
    p.eigenspace.centring = centring;
    Result<DescriptorModel> m =
        ClassTrainer(p).Train(DescriptorKind::kEigenCss, train.positives, train.negatives);
    ASSERT_TRUE(m.ok()) << m.status().ToString();
    EXPECT_EQ(m->kind, DescriptorKind::kEigenCss);
    EXPECT_EQ(m->positives, 40);
    EXPECT_EQ(m->negatives, 90);
    ASSERT_TRUE(m->eigenspace.has_value());
    EXPECT_EQ(m->eigenspace->input_dimension(), 200);
    EXPECT_EQ(m->eigenspace->centring(), centring);
    EXPECT_EQ(m->svm.dimension(), m->eigenspace->basis_size());
    EXPECT_GE(m->svm.selection().cv_auc, 0.95);
    EXPECT_GE(HeldOutAuc(*m, test), 0.95);
    EXPECT_EQ(m->ClassifierInput(train.negatives[0]), m->eigenspace->Project(train.negatives[0]));
    EXPECT_EQ(m->Score(train.negatives[0]),
              m->svm.Score(m->eigenspace->Project(train.negatives[0])));
  }
}

// Real silhouettes: each Kimia-99 class against the other eight, trained on the even
// and tested on the odd images (5 + 44 / 6 + 44 shapes): the eigenspace and SVM never see
// the test shapes. Measured held-out AUC 0.835 (hands) to 1.0, mean 0.965.
TEST(ClassTrainerTest, KimiaClassAgainstTheRestHeldOut) {
  EigenCssDescriptor d({});
  std::vector<std::vector<FeatureVector>> by_class(10);
  for (int cls = 1; cls <= 9; ++cls) {
    for (int k = 1; k <= 11; ++k) {
      Result<FeatureVector> x = d.Compute(testing::KimiaContour(cls, k));
      ASSERT_TRUE(x.ok()) << "class " << cls << " image " << k << ": " << x.status().ToString();
      by_class[cls].push_back(*x);
    }
  }
  double sum = 0;
  for (int cls = 1; cls <= 9; ++cls) {
    ContourSets train, test;
    for (int c = 1; c <= 9; ++c) {
      for (int k = 0; k < 11; ++k) {
        ContourSets& s = k % 2 == 0 ? train : test;
        (c == cls ? s.positives : s.negatives).push_back(by_class[c][k]);
      }
    }
    Result<DescriptorModel> m =
        ClassTrainer({}).Train(DescriptorKind::kEigenCss, train.positives, train.negatives);
    ASSERT_TRUE(m.ok()) << m.status().ToString();
    const double auc = HeldOutAuc(*m, test);
    EXPECT_GE(auc, 0.75) << "class " << cls;
    sum += auc;
  }
  EXPECT_GE(sum / 9, 0.9);
}

TEST(ClassTrainerTest, ModelRebuiltFromItsPartsScoresIdentically) {
  const ContourSets train = MakeSets(12, 24, 3);
  Result<DescriptorModel> m =
      ClassTrainer({}).Train(DescriptorKind::kEigenCss, train.positives, train.negatives);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  const EigenCssSpace& e = *m->eigenspace;
  const SvmClassifier& s = m->svm;
  DescriptorModel back{
      m->kind,
      *EigenCssSpace::FromParts(e.centring(), e.basis(), e.class_mean(), e.singular_values()),
      *SvmClassifier::FromParts(s.SerializeModel(), s.feature_mean(), s.feature_scale(),
                                s.score_sign(), s.selection()),
      m->positives, m->negatives};
  for (const FeatureVector& x : train.negatives) EXPECT_EQ(back.Score(x), m->Score(x));
}

TEST(ClassTrainerTest, TooFewExamplesIsAFailedPreconditionWithCounts) {
  const ContourSets s = MakeSets(2, 10, 4);
  Result<DescriptorModel> m =
      ClassTrainer({}).Train(DescriptorKind::kEigenCss, s.positives, s.negatives);
  ASSERT_EQ(m.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(m.status().message().find("2 positive (need 3)"), std::string::npos)
      << m.status().message();
  EXPECT_NE(m.status().message().find("10 negative (need 3)"), std::string::npos);
  const ContourSets few_negatives = MakeSets(5, 1, 5);
  EXPECT_EQ(ClassTrainer({})
                .Train(DescriptorKind::kEigenCss, few_negatives.positives, few_negatives.negatives)
                .status()
                .code(),
            StatusCode::kFailedPrecondition);
}

TEST(ClassTrainerTest, MalformedFeaturesAreInvalidArguments) {
  ContourSets s = MakeSets(5, 5, 6);
  const ClassTrainer trainer({});
  auto ragged = s;
  ragged.negatives[2] = FeatureVector::Zero(7);
  EXPECT_EQ(
      trainer.Train(DescriptorKind::kEigenCss, ragged.positives, ragged.negatives).status().code(),
      StatusCode::kInvalidArgument);
  auto nan = s;
  nan.positives[1](3) = std::nan("");
  EXPECT_EQ(trainer.Train(DescriptorKind::kEigenCss, nan.positives, nan.negatives).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(
      trainer.Train(static_cast<DescriptorKind>(42), s.positives, s.negatives).status().code(),
      StatusCode::kInvalidArgument);
  ClassTrainer::Params bad;
  bad.min_positives = 1;
  EXPECT_EQ(bad.Validate().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(
      ClassTrainer(bad).Train(DescriptorKind::kEigenCss, s.positives, s.negatives).status().code(),
      StatusCode::kInvalidArgument);
}

TEST(ClassModelTest, FindMeanAucAndWrongSizes) {
  const ContourSets s = MakeSets(8, 16, 7);
  Result<DescriptorModel> m =
      ClassTrainer({}).Train(DescriptorKind::kEigenCss, s.positives, s.negatives);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  ClassModel model;
  model.class_name = "star5";
  EXPECT_EQ(model.Find(DescriptorKind::kEigenCss), nullptr);
  EXPECT_EQ(model.MeanCvAuc(), 0.0);
  const double auc = m->svm.selection().cv_auc;
  model.descriptors.push_back(std::move(*m));
  ASSERT_NE(model.Find(DescriptorKind::kEigenCss), nullptr);
  EXPECT_EQ(model.Find(DescriptorKind::kEigenCss)->positives, 8);
  EXPECT_DOUBLE_EQ(model.MeanCvAuc(), auc);
  // A feature of another size (descriptor Params changed since training) is never the
  // class, and never NaN.
  EXPECT_EQ(model.descriptors[0].Score(FeatureVector::Ones(150)),
            std::numeric_limits<double>::lowest());
}

}  // namespace
}  // namespace silhouette
