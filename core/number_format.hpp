// Fixed-point text for tables and CSV files; "n/a" for NaN and infinities,
// so that a missing metric reads as missing instead of as a number.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

namespace meshlm {

inline std::string format_fixed(double v, int precision = 3) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", precision, v);
  return buf;
}

// "mean [lo, hi]" (a confidence interval), each value times `scale`; the
// bracket is left out when the interval is missing.
inline std::string format_interval(double mean, double lo, double hi, double scale = 1, int precision = 3) {
  std::string s = format_fixed(mean * scale, precision);
  if (std::isfinite(lo) && std::isfinite(hi))
    s += " [" + format_fixed(lo * scale, precision) + ", " + format_fixed(hi * scale, precision) + "]";
  return s;
}

}  // namespace meshlm
