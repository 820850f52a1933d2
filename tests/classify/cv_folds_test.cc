#include "silhouette/classify/cv_folds.h"

#include <gtest/gtest.h>

#include <map>
#include <set>

namespace silhouette {
namespace {

// 30 groups of 1-6 examples; groups 0-9 positive, the rest negative, group 3 mixed.
void MakeGroups(std::vector<int>* labels, std::vector<int64_t>* groups) {
  for (int g = 0; g < 30; ++g) {
    for (int i = 0; i <= g % 6; ++i) {
      groups->push_back(100 + 7 * g);  // ids need not be dense
      labels->push_back(g < 10 && !(g == 3 && i == 0) ? 1 : 0);
    }
  }
}

TEST(CvFoldsTest, GroupsNeverSpanTwoFoldsAndEveryFoldHasBothClasses) {
  std::vector<int> labels;
  std::vector<int64_t> groups;
  MakeGroups(&labels, &groups);
  const int k = UsableFolds(labels, groups, 5);
  EXPECT_EQ(k, 5);
  const std::vector<int> fold = StratifiedGroupFolds(labels, groups, k, 7);
  ASSERT_EQ(fold.size(), labels.size());
  std::map<int64_t, std::set<int>> folds_of_group;
  std::vector<int> pos(k, 0), neg(k, 0);
  for (size_t i = 0; i < fold.size(); ++i) {
    ASSERT_GE(fold[i], 0);
    ASSERT_LT(fold[i], k);
    folds_of_group[groups[i]].insert(fold[i]);
    (labels[i] ? pos : neg)[fold[i]]++;
  }
  for (const auto& [g, f] : folds_of_group) EXPECT_EQ(f.size(), 1u) << "group " << g;
  for (int f = 0; f < k; ++f) {
    EXPECT_GT(pos[f], 0) << "fold " << f;
    EXPECT_GT(neg[f], 0) << "fold " << f;
  }
}

TEST(CvFoldsTest, GroupedFoldsStayBalancedAndAreSeeded) {
  std::vector<int> labels;
  std::vector<int64_t> groups;
  MakeGroups(&labels, &groups);
  const std::vector<int> a = StratifiedGroupFolds(labels, groups, 3, 1);
  EXPECT_EQ(a, StratifiedGroupFolds(labels, groups, 3, 1));
  EXPECT_NE(a, StratifiedGroupFolds(labels, groups, 3, 2));
  std::vector<int> pos(3, 0);
  int total = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    pos[a[i]] += labels[i];
    total += labels[i];
  }
  // Groups of at most 6 positives: the greedy keeps each fold within one group of 1/3.
  for (int f = 0; f < 3; ++f) EXPECT_NEAR(pos[f], total / 3.0, 6.0) << "fold " << f;
}

TEST(CvFoldsTest, WithoutGroupsEachClassIsDealtEvenly) {
  std::vector<int> labels(23, 0);
  for (int i = 0; i < 8; ++i) labels[i * 2] = 1;
  const std::vector<int> fold = StratifiedGroupFolds(labels, {}, 4, 3);
  std::vector<int> pos(4, 0), neg(4, 0);
  for (size_t i = 0; i < fold.size(); ++i) (labels[i] ? pos : neg)[fold[i]]++;
  for (int f = 0; f < 4; ++f) {
    EXPECT_EQ(pos[f], 2);
    EXPECT_GE(neg[f], 3);
    EXPECT_LE(neg[f], 4);
  }
}

TEST(CvFoldsTest, UsableFoldsCountsGroupsHoldingEachClass) {
  // Two positive groups (one scan of three views, one of one), many negatives.
  const std::vector<int> labels = {1, 1, 1, 1, 0, 0, 0, 0, 0};
  const std::vector<int64_t> groups = {5, 5, 5, 6, 7, 8, 9, 10, 11};
  EXPECT_EQ(UsableFolds(labels, groups, 5), 2);
  EXPECT_EQ(UsableFolds(labels, {}, 5), 4);  // one group per example
  EXPECT_EQ(UsableFolds(labels, {5, 5, 5, 5, 7, 8, 9, 10, 11}, 5), 1);
}

}  // namespace
}  // namespace silhouette
