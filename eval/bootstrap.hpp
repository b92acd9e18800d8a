// Confidence intervals for means over eval samples: the percentile bootstrap
// (resample the samples with replacement, take the mean, read the 2.5th and
// 97.5th percentiles of those means). Seeded, so a report is reproducible.
#pragma once

#include <cstdint>
#include <vector>

namespace meshlm {

struct BootstrapOptions {
  int resamples = 2000;
  double level = 0.95;
  std::uint64_t seed = 0;
};

struct Interval {
  double mean = 0, lo = 0, hi = 0;  // NaN when no value is finite
  long n = 0;                       // finite values the mean is over
};

// Non-finite values are left out (as the means of a summary leave them out).
// One value gives lo = hi = NaN: a single sample says nothing of its spread.
Interval bootstrap_mean(const std::vector<double>& values, const BootstrapOptions& options = {});

// Two rows of per-shape values over the same shapes (a[i] and b[i] belong to
// shape i; NaN where a row has no value, such as a generation that did not
// decode). Resampling shapes and averaging their differences is the paired
// bootstrap: a shape's two values stay together, so what the shapes share
// (a hard shape is hard for both) cancels, and the interval is far narrower
// than the two unpaired ones.
struct PairedDifference {
  Interval difference;  // mean of a[i] - b[i] over shapes where both are finite
  long wins = 0;        // shapes where a has a value and b has none or a larger one (lower is better)
  long shapes = 0;      // all shapes
};
PairedDifference paired_difference(const std::vector<double>& a, const std::vector<double>& b,
                                   const BootstrapOptions& options = {});

// Two intervals that do not overlap: the difference of their means is larger
// than either's uncertainty (conservative: a paired test finds more).
bool intervals_separate(const Interval& a, const Interval& b);

}  // namespace meshlm
