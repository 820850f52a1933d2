// Fold assignment for the SVM's cross-validation (Stiene 2006 sec. 4 picks each
// descriptor's kernel by AUC; the folds decide how honest that AUC is). Examples of one
// group (the contours of one scan: its three training views are near copies) always
// share a fold, so every held-out score comes from a model that saw nothing of its
// group. Pure functions: thread-safe.
#pragma once

#include <cstdint>
#include <vector>

namespace silhouette {

// The number of folds `StratifiedGroupFolds` uses: at most `wanted`, and no more than
// the groups holding a positive or the groups holding a negative (each fold needs both
// classes). `groups` empty means one group per example.
int UsableFolds(const std::vector<int>& labels, const std::vector<int64_t>& groups, int wanted);

// Fold index in [0, k) per example. Requires labels of 0/1, groups empty or one per
// label, and 2 <= k <= UsableFolds(labels, groups, k). Groups are visited in a seeded
// shuffled order (largest first) and each goes to the fold with the fewest of the
// group's majority class so far, ties to the fold with fewest examples; so every fold
// holds both classes and their proportions stay close to the whole set's. Without
// groups this deals each class round-robin (floor or ceil of 1/k of each per fold).
std::vector<int> StratifiedGroupFolds(const std::vector<int>& labels,
                                      const std::vector<int64_t>& groups, int k, uint64_t seed);

}  // namespace silhouette
