#include "silhouette/classify/roc.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace silhouette {
namespace {

// The Mann-Whitney reading of the AUC: the fraction of (positive, negative) pairs in
// which the positive scores higher, ties counting one half.
double MannWhitneyAuc(const std::vector<double>& s, const std::vector<int>& y) {
  double wins = 0;
  int pairs = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    for (size_t j = 0; j < s.size(); ++j) {
      if (y[i] != 1 || y[j] != 0) continue;
      ++pairs;
      wins += s[i] > s[j] ? 1.0 : (s[i] == s[j] ? 0.5 : 0.0);
    }
  }
  return wins / pairs;
}

TEST(RocTest, PerfectReversedAndTiedScores) {
  const std::vector<int> y = {1, 1, 1, 0, 0};
  EXPECT_DOUBLE_EQ(ComputeRoc({0.9, 0.8, 0.7, 0.2, 0.1}, y)->auc, 1.0);
  EXPECT_DOUBLE_EQ(ComputeRoc({0.1, 0.2, 0.3, 0.8, 0.9}, y)->auc, 0.0);
  const Result<RocCurve> tied = ComputeRoc({0.5, 0.5, 0.5, 0.5, 0.5}, y);
  EXPECT_DOUBLE_EQ(tied->auc, 0.5);
  ASSERT_EQ(tied->points.size(), 2u);  // (0,0) and one point for the single distinct score
  EXPECT_DOUBLE_EQ(tied->points[1].fp_rate, 1.0);
  EXPECT_DOUBLE_EQ(tied->points[1].tp_rate, 1.0);
}

// Worked by hand: scores with labels  0.9+ 0.8- 0.7+ 0.7- 0.6+ 0.3- 0.2- (P = 3, N = 4).
// Pairs won by a positive: 0.9 beats all 4; 0.7 beats 0.3, 0.2 and ties 0.7 (2.5);
// 0.6 beats 0.3, 0.2 (2). AUC = (4 + 2.5 + 2) / 12 = 8.5 / 12.
TEST(RocTest, SmallExampleByHand) {
  const std::vector<double> s = {0.9, 0.8, 0.7, 0.7, 0.6, 0.3, 0.2};
  const std::vector<int> y = {1, 0, 1, 0, 1, 0, 0};
  Result<RocCurve> roc = ComputeRoc(s, y);
  ASSERT_TRUE(roc.ok());
  EXPECT_DOUBLE_EQ(roc->auc, 8.5 / 12);
  EXPECT_DOUBLE_EQ(roc->auc, MannWhitneyAuc(s, y));
  // Points: +inf (0,0); 0.9 (0,1/3); 0.8 (1/4,1/3); 0.7 (2/4,2/3); 0.6 (2/4,1);
  // 0.3 (3/4,1); 0.2 (1,1).
  const std::vector<RocPoint> expected = {{std::numeric_limits<double>::infinity(), 0, 0},
                                          {0.9, 0, 1.0 / 3},
                                          {0.8, 0.25, 1.0 / 3},
                                          {0.7, 0.5, 2.0 / 3},
                                          {0.6, 0.5, 1.0},
                                          {0.3, 0.75, 1.0},
                                          {0.2, 1.0, 1.0}};
  ASSERT_EQ(roc->points.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(roc->points[i].threshold, expected[i].threshold) << i;
    EXPECT_DOUBLE_EQ(roc->points[i].fp_rate, expected[i].fp_rate) << i;
    EXPECT_DOUBLE_EQ(roc->points[i].tp_rate, expected[i].tp_rate) << i;
  }
  // Order of the input does not matter.
  EXPECT_DOUBLE_EQ(ComputeRoc({0.2, 0.7, 0.9, 0.3, 0.6, 0.7, 0.8}, {0, 1, 1, 0, 1, 0, 0})->auc,
                   8.5 / 12);
}

TEST(RocTest, AgreesWithMannWhitneyOnRandomTiedScores) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> level(0, 9);  // few distinct values: many ties
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<double> s;
    std::vector<int> y;
    for (int i = 0; i < 40; ++i) {
      y.push_back(i % 3 == 0);
      s.push_back(level(rng) + (y.back() ? 1.5 : 0.0));
    }
    EXPECT_NEAR(ComputeRoc(s, y)->auc, MannWhitneyAuc(s, y), 1e-12);
  }
}

TEST(RocTest, BestAccuracyThreshold) {
  // Separable with a gap: the threshold sits midway, accuracy 1.
  Result<ThresholdChoice> t = BestAccuracyThreshold({3, 2, 1, -1, -2}, {1, 1, 1, 0, 0});
  ASSERT_TRUE(t.ok());
  EXPECT_DOUBLE_EQ(t->threshold, 0.0);
  EXPECT_DOUBLE_EQ(t->accuracy, 1.0);
  // The hand example above: accuracy (tp + tn) / 7 is 4/7 at +inf, 5/7 at 0.85 (tp 1,
  // fp 0), 4/7, 4/7, then 5/7 again at 0.45 (tp 3, fp 2): the tie keeps the higher 0.85.
  t = BestAccuracyThreshold({0.9, 0.8, 0.7, 0.7, 0.6, 0.3, 0.2}, {1, 0, 1, 0, 1, 0, 0});
  EXPECT_DOUBLE_EQ(t->accuracy, 5.0 / 7);
  EXPECT_DOUBLE_EQ(t->threshold, 0.85);
  // Everything negative is best when positives score lowest: threshold above all.
  t = BestAccuracyThreshold({0.1, 0.9, 0.8, 0.7}, {1, 0, 0, 0});
  EXPECT_DOUBLE_EQ(t->accuracy, 0.75);
  EXPECT_GT(t->threshold, 0.9);
  // Everything positive: threshold below all.
  t = BestAccuracyThreshold({0.1, 0.9, 0.8, 0.7}, {0, 1, 1, 1});
  EXPECT_DOUBLE_EQ(t->accuracy, 1.0);
  EXPECT_LT(t->threshold, 0.7);
  EXPECT_GT(t->threshold, 0.1);
}

TEST(RocTest, BadInputs) {
  EXPECT_EQ(ComputeRoc({1, 2}, {1}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ComputeRoc({1, 2}, {1, 1}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ComputeRoc({1, std::nan("")}, {1, 0}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ComputeRoc({1, INFINITY}, {1, 0}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ComputeRoc({1, 2}, {1, 2}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ComputeRoc({}, {}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(BestAccuracyThreshold({1, 2}, {0, 0}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(BestAccuracyThreshold({1}, {0, 1}).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace silhouette
