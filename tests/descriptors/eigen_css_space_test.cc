#include "silhouette/descriptors/eigen_css_space.h"

#include <gtest/gtest.h>

#include <random>

#include "silhouette/descriptors/eigen_css.h"
#include "tests/descriptors/test_shapes.h"

namespace silhouette {
namespace {

using Centring = EigenCssSpace::Centring;

std::vector<FeatureVector> RandomVectors(int n, int d, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<FeatureVector> out;
  for (int i = 0; i < n; ++i) {
    FeatureVector x(d);
    for (int j = 0; j < d; ++j) x(j) = 3.0 + g(rng) * (1 + j % 4);
    out.push_back(x);
  }
  return out;
}

EigenCssSpace MustFit(const std::vector<FeatureVector>& x, EigenCssSpace::Params p) {
  Result<EigenCssSpace> s = EigenCssSpace::Fit(x, p);
  EXPECT_TRUE(s.ok()) << s.status().ToString();
  return *s;
}

FeatureVector Centred(const EigenCssSpace& s, const FeatureVector& x) {
  if (s.centring() == Centring::kPerVectorMean) return (x.array() - x.mean()).matrix();
  return x - s.class_mean();
}

class EigenCssSpaceCentringTest : public ::testing::TestWithParam<Centring> {};

TEST_P(EigenCssSpaceCentringTest, BasisIsOrthonormalAndReconstructsTheTrainingSet) {
  const auto x = RandomVectors(30, 200, 1);
  const EigenCssSpace s = MustFit(x, {.centring = GetParam()});
  const Eigen::MatrixXd& u = s.basis();
  EXPECT_EQ(u.rows(), 200);
  EXPECT_LE((u.transpose() * u - Eigen::MatrixXd::Identity(u.cols(), u.cols())).norm(), 1e-10);
  // Class-mean centring removes one dimension (the columns sum to zero); per-vector
  // centring does not, with n < d - 1 generic vectors.
  EXPECT_EQ(s.basis_size(), GetParam() == Centring::kClassMean ? 29 : 30);
  for (int i = 1; i < s.basis_size(); ++i) {
    EXPECT_GE(s.singular_values()(i - 1), s.singular_values()(i));
  }
  EXPECT_GT(s.singular_values().minCoeff(), 0);
  // Every centred training vector lies in the span: U U^T y = y.
  for (const FeatureVector& xi : x) {
    const FeatureVector y = Centred(s, xi);
    EXPECT_LE((u * s.Project(xi) - y).norm(), 1e-9 * y.norm());
    EXPECT_NEAR(s.Project(xi).norm(), y.norm(), 1e-9 * y.norm());  // an isometry on the span
  }
  // A vector from outside the class is not reproduced: the test can fail.
  const FeatureVector other = RandomVectors(1, 200, 99)[0];
  const FeatureVector y = Centred(s, other);
  EXPECT_GT((u * s.Project(other) - y).norm(), 0.5 * y.norm());
}

TEST_P(EigenCssSpaceCentringTest, FromPartsReproducesProjections) {
  const auto x = RandomVectors(12, 50, 2);
  const EigenCssSpace s = MustFit(x, {.centring = GetParam()});
  Result<EigenCssSpace> back =
      EigenCssSpace::FromParts(s.centring(), s.basis(), s.class_mean(), s.singular_values());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->centring(), GetParam());
  for (const FeatureVector& v : RandomVectors(5, 50, 3)) EXPECT_EQ(back->Project(v), s.Project(v));
}

INSTANTIATE_TEST_SUITE_P(BothReadings, EigenCssSpaceCentringTest,
                         ::testing::Values(Centring::kPerVectorMean, Centring::kClassMean));

TEST(EigenCssSpaceTest, TheTwoCentringsDiffer) {
  const auto x = RandomVectors(20, 40, 4);
  const EigenCssSpace per_vector = MustFit(x, {.centring = Centring::kPerVectorMean});
  const EigenCssSpace class_mean = MustFit(x, {.centring = Centring::kClassMean});
  // Per-vector: adding a constant to every entry changes nothing.
  const FeatureVector v = x[3];
  const FeatureVector shifted = (v.array() + 7.5).matrix();
  EXPECT_LE((per_vector.Project(v) - per_vector.Project(shifted)).norm(), 1e-9);
  EXPECT_GT((class_mean.Project(v) - class_mean.Project(shifted)).norm(), 1.0);
  // Class mean: the mean itself projects to the origin.
  EXPECT_LE(class_mean.Project(class_mean.class_mean()).norm(), 1e-9);
  EXPECT_GT(per_vector.Project(per_vector.class_mean()).norm(), 1e-3);
}

TEST(EigenCssSpaceTest, MaxBasisVectorsKeepsTheLeadingOnes) {
  const auto x = RandomVectors(25, 60, 5);
  const EigenCssSpace all = MustFit(x, {.centring = Centring::kClassMean});
  const EigenCssSpace five = MustFit(x, {.centring = Centring::kClassMean, .max_basis_vectors = 5});
  EXPECT_EQ(all.basis_size(), 24);
  EXPECT_EQ(five.basis_size(), 5);
  EXPECT_EQ(five.singular_values(), all.singular_values().head(5));
  EXPECT_LE((five.Project(x[0]).cwiseAbs() - all.Project(x[0]).head(5).cwiseAbs()).norm(),
            1e-9);  // same vectors up to sign
  EXPECT_EQ(MustFit(x, {.centring = Centring::kClassMean, .max_basis_vectors = 500}).basis_size(),
            24);
}

TEST(EigenCssSpaceTest, RealEigenCssFeatures) {
  EigenCssDescriptor d({});
  std::vector<FeatureVector> humans;
  for (int k = 1; k <= 11; ++k) {
    Result<FeatureVector> x = d.Compute(testing::KimiaContour(4, k));
    ASSERT_TRUE(x.ok()) << x.status().ToString();
    humans.push_back(*x);
  }
  for (Centring c : {Centring::kPerVectorMean, Centring::kClassMean}) {
    const EigenCssSpace s = MustFit(humans, {.centring = c});
    EXPECT_EQ(s.input_dimension(), 200);
    EXPECT_EQ(s.basis_size(), c == Centring::kClassMean ? 10 : 11);
    EXPECT_TRUE(s.Project(humans[0]).allFinite());
  }
}

TEST(EigenCssSpaceTest, BadInputs) {
  auto x = RandomVectors(5, 10, 6);
  EXPECT_EQ(EigenCssSpace::Fit({x[0]}, {}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(EigenCssSpace::Fit({}, {}).status().code(), StatusCode::kInvalidArgument);
  auto mixed = x;
  mixed[2] = FeatureVector::Zero(9);
  EXPECT_EQ(EigenCssSpace::Fit(mixed, {}).status().code(), StatusCode::kInvalidArgument);
  auto nan = x;
  nan[1](4) = std::nan("");
  EXPECT_EQ(EigenCssSpace::Fit(nan, {}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(EigenCssSpace::Fit(x, {.max_basis_vectors = -1}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(EigenCssSpace::Fit(x, {.centring = static_cast<Centring>(7)}).status().code(),
            StatusCode::kInvalidArgument);
  // Convex positives: all-zero Eigen-CSS features, nothing to span.
  std::vector<FeatureVector> zeros(4, FeatureVector::Zero(200));
  EXPECT_EQ(EigenCssSpace::Fit(zeros, {}).status().code(), StatusCode::kFailedPrecondition);

  const EigenCssSpace s = MustFit(x, {});
  EXPECT_FALSE(
      EigenCssSpace::FromParts(s.centring(), s.basis(), FeatureVector::Zero(3), s.singular_values())
          .ok());
  EXPECT_FALSE(EigenCssSpace::FromParts(s.centring(), s.basis(), s.class_mean(),
                                        FeatureVector::Zero(s.basis_size() + 1))
                   .ok());
  EXPECT_FALSE(EigenCssSpace::FromParts(static_cast<Centring>(3), s.basis(), s.class_mean(),
                                        s.singular_values())
                   .ok());
  EXPECT_FALSE(EigenCssSpace::FromParts(s.centring(), Eigen::MatrixXd(), Eigen::VectorXd(),
                                        Eigen::VectorXd())
                   .ok());
  // The wrong input size answers the origin rather than reading out of bounds.
  EXPECT_EQ(s.Project(FeatureVector::Ones(3)), Eigen::VectorXd::Zero(s.basis_size()));
}

}  // namespace
}  // namespace silhouette
