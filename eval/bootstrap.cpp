#include "eval/bootstrap.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "core/error.hpp"
#include "core/statistics.hpp"

namespace meshlm {

Interval bootstrap_mean(const std::vector<double>& values, const BootstrapOptions& o) {
  MESHLM_CHECK(o.resamples > 0, "bootstrap: resamples must be positive");
  MESHLM_CHECK(o.level > 0 && o.level < 1, "bootstrap: level must lie in (0, 1)");
  std::vector<double> v;
  for (double x : values)
    if (std::isfinite(x)) v.push_back(x);
  Interval out;
  out.n = static_cast<long>(v.size());
  if (v.empty()) {
    out.mean = out.lo = out.hi = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  double sum = 0;
  for (double x : v) sum += x;
  out.mean = sum / static_cast<double>(v.size());
  if (v.size() == 1) {
    out.lo = out.hi = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  // mt19937_64 and a plain modulo-free draw keep the resamples identical
  // across standard libraries (uniform_int_distribution is not specified).
  std::mt19937_64 rng(o.seed);
  const std::uint64_t n = v.size();
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % n;
  std::vector<double> means(static_cast<std::size_t>(o.resamples));
  for (double& m : means) {
    double s = 0;
    for (std::uint64_t k = 0; k < n; ++k) {
      std::uint64_t r;
      do r = rng(); while (r >= limit);
      s += v[r % n];
    }
    m = s / static_cast<double>(n);
  }
  std::sort(means.begin(), means.end());
  const double tail = (1 - o.level) / 2;
  out.lo = quantile_of_sorted(means, tail);
  out.hi = quantile_of_sorted(means, 1 - tail);
  return out;
}

PairedDifference paired_difference(const std::vector<double>& a, const std::vector<double>& b, const BootstrapOptions& o) {
  MESHLM_CHECK(a.size() == b.size(), "paired_difference: " << a.size() << " values against " << b.size());
  PairedDifference p;
  p.shapes = static_cast<long>(a.size());
  std::vector<double> differences;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a[i])) continue;
    if (!std::isfinite(b[i])) {
      ++p.wins;
      continue;
    }
    differences.push_back(a[i] - b[i]);
    p.wins += a[i] < b[i];
  }
  p.difference = bootstrap_mean(differences, o);
  return p;
}

bool intervals_separate(const Interval& a, const Interval& b) {
  for (double x : {a.lo, a.hi, b.lo, b.hi})
    if (!std::isfinite(x)) return false;
  return a.hi < b.lo || b.hi < a.lo;
}

}  // namespace meshlm
