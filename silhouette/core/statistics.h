// Small order statistics shared by the stages. Pure functions: thread-safe.
#pragma once

#include <algorithm>
#include <vector>

namespace silhouette {

// The median of `v` (the mean of the two middle values for an even count; 0 for none).
// Takes a copy: the caller's order is kept.
inline double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  if (v.size() % 2 == 1) return v[mid];
  return 0.5 * (v[mid] + *std::max_element(v.begin(), v.begin() + mid));
}

}  // namespace silhouette
