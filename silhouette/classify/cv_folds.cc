#include "silhouette/classify/cv_folds.h"

#include <algorithm>
#include <map>
#include <random>

namespace silhouette {
namespace {

struct Group {
  std::vector<int> rows;
  int positives = 0;
  int negatives() const { return static_cast<int>(rows.size()) - positives; }
};

// Groups in first-seen order; one per example when `groups` is empty.
std::vector<Group> CollectGroups(const std::vector<int>& labels,
                                 const std::vector<int64_t>& groups) {
  std::vector<Group> out;
  std::map<int64_t, size_t> index;
  for (size_t i = 0; i < labels.size(); ++i) {
    size_t g = out.size();
    if (!groups.empty()) {
      auto [it, added] = index.emplace(groups[i], out.size());
      g = it->second;
      if (!added) {
        out[g].rows.push_back(static_cast<int>(i));
        out[g].positives += labels[i] == 1;
        continue;
      }
    }
    out.push_back(Group{{static_cast<int>(i)}, labels[i] == 1 ? 1 : 0});
  }
  return out;
}

// Fisher-Yates with the engine's raw output: std::shuffle differs between standard
// libraries, mt19937_64 does not.
template <typename T>
void SeededShuffle(std::vector<T>& v, std::mt19937_64& rng) {
  for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[rng() % i]);
}

}  // namespace

int UsableFolds(const std::vector<int>& labels, const std::vector<int64_t>& groups, int wanted) {
  int with_positive = 0, with_negative = 0;
  for (const Group& g : CollectGroups(labels, groups)) {
    with_positive += g.positives > 0;
    with_negative += g.negatives() > 0;
  }
  return std::min({wanted, with_positive, with_negative});
}

std::vector<int> StratifiedGroupFolds(const std::vector<int>& labels,
                                      const std::vector<int64_t>& groups, int k, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<int> fold(labels.size(), 0);
  if (groups.empty()) {
    for (int cls = 0; cls <= 1; ++cls) {
      std::vector<int> idx;
      for (size_t i = 0; i < labels.size(); ++i) {
        if (labels[i] == cls) idx.push_back(static_cast<int>(i));
      }
      SeededShuffle(idx, rng);
      for (size_t i = 0; i < idx.size(); ++i) fold[idx[i]] = static_cast<int>(i % k);
    }
    return fold;
  }

  std::vector<Group> all = CollectGroups(labels, groups);
  SeededShuffle(all, rng);
  // Largest first, so the small groups even out what the large ones leave.
  std::stable_sort(all.begin(), all.end(),
                   [](const Group& a, const Group& b) { return a.rows.size() > b.rows.size(); });
  std::vector<int> pos(k, 0), neg(k, 0);
  // First give every fold one positive group and one negative group, so that no fold
  // lacks a class (k <= UsableFolds guarantees there are enough of each).
  std::vector<bool> placed(all.size(), false);
  auto place = [&](size_t g, int f) {
    for (int r : all[g].rows) fold[r] = f;
    pos[f] += all[g].positives;
    neg[f] += all[g].negatives();
    placed[g] = true;
  };
  for (int cls = 1; cls >= 0; --cls) {
    for (int f = 0; f < k; ++f) {
      if ((cls == 1 ? pos[f] : neg[f]) > 0) continue;
      for (size_t g = 0; g < all.size(); ++g) {
        if (placed[g]) continue;
        if ((cls == 1 ? all[g].positives : all[g].negatives()) == 0) continue;
        place(g, f);
        break;
      }
    }
  }
  for (size_t g = 0; g < all.size(); ++g) {
    if (placed[g]) continue;
    const bool mostly_positive = all[g].positives * 2 >= static_cast<int>(all[g].rows.size());
    const std::vector<int>& by = mostly_positive ? pos : neg;
    int best = 0;
    for (int f = 1; f < k; ++f) {
      const bool fewer = by[f] < by[best];
      const bool tie_smaller = by[f] == by[best] && pos[f] + neg[f] < pos[best] + neg[best];
      if (fewer || tie_smaller) best = f;
    }
    place(g, best);
  }
  return fold;
}

}  // namespace silhouette
