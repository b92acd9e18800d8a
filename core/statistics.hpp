// Order statistics shared by the commands and benchmarks.
#pragma once

#include <algorithm>
#include <vector>

namespace meshlm {

// The q-quantile (0..1) of values already sorted ascending, by linear
// interpolation between order statistics (numpy's default); 0 for none.
inline double quantile_of_sorted(const std::vector<double>& v, double q) {
  if (v.empty()) return 0;
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(pos);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

inline double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return quantile_of_sorted(v, q);
}

inline double median(std::vector<double> v) { return quantile(std::move(v), 0.5); }

}  // namespace meshlm
