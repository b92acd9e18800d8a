#include "core/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace meshlm {

std::string svg_line_plot(const std::string& y_label, const std::string& x_label, const std::vector<PlotSeries>& series) {
  const double w = 640, h = 360, pad = 48;
  double x_max = 0, lo = 1e300, hi = -1e300;
  for (const PlotSeries& s : series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      x_max = std::max(x_max, s.x[i]);
      lo = std::min(lo, s.low.empty() ? s.y[i] : s.low[i]);
      hi = std::max(hi, s.high.empty() ? s.y[i] : s.high[i]);
    }
  }
  if (x_max <= 0) x_max = 1;
  // From 0 (losses and distances are not negative), so a floor at the
  // lowest value stays visible above the axis.
  lo = std::min(lo, 0.0);
  if (!(hi > lo)) hi = lo + 1;  // no points, or all at 0
  auto x = [&](double v) { return pad + (w - 2 * pad) * v / x_max; };
  auto y = [&](double v) { return h - pad - (h - 2 * pad) * (v - lo) / (hi - lo); };
  std::ostringstream label;
  label << y_label << " (" << hi << " top, " << lo << " bottom)";
  std::ostringstream out;
  out << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w << "' height='" << h
      << "' font-family='sans-serif' font-size='12'>\n"
      << "<rect width='100%' height='100%' fill='white'/>\n"
      << "<line x1='" << pad << "' y1='" << h - pad << "' x2='" << w - pad << "' y2='" << h - pad << "' stroke='black'/>\n"
      << "<line x1='" << pad << "' y1='" << pad << "' x2='" << pad << "' y2='" << h - pad << "' stroke='black'/>\n"
      << "<text x='" << pad << "' y='" << pad - 10 << "'>" << label.str() << "</text>\n"
      << "<text x='" << w - pad - 160 << "' y='" << h - pad + 30 << "'>" << x_label << " " << x_max << "</text>\n";
  // Each name gets its own width (about 7 px a character at 12 px), so the
  // legend of a sweep's runs does not overlap.
  auto legend_width = [](const PlotSeries& s) { return std::max(70.0, 7.0 * static_cast<double>(s.name.size()) + 14); };
  // One row at the top right; a column there when the row would not fit.
  double row = 0, widest = 0;
  for (const PlotSeries& s : series) {
    row += legend_width(s);
    widest = std::max(widest, legend_width(s));
  }
  // The row shares the top line with the axis label: it must fit right of it.
  const bool one_row = row <= w - 2 * pad - 7.0 * static_cast<double>(label.str().size()) - 10;
  double legend_x = one_row ? w - pad - row : w - pad - widest, legend_y = pad;
  for (const PlotSeries& s : series) {
    out << "<polyline fill='none' stroke='" << s.colour << "' stroke-width='" << s.width << "'"
        << (s.dashed ? " stroke-dasharray='6,4'" : "") << " points='";
    for (std::size_t i = 0; i < s.x.size(); ++i) out << x(s.x[i]) << ',' << y(s.y[i]) << ' ';
    out << "'/>\n";
    // A dot per point of a series with intervals (a probe), which also shows
    // a series of one point, where the line draws nothing.
    if (!s.low.empty())
      for (std::size_t i = 0; i < s.x.size(); ++i)
        out << "<circle cx='" << x(s.x[i]) << "' cy='" << y(s.y[i]) << "' r='3' fill='" << s.colour << "'/>\n";
    for (std::size_t i = 0; i < s.low.size() && i < s.x.size(); ++i)
      out << "<line x1='" << x(s.x[i]) << "' y1='" << y(s.low[i]) << "' x2='" << x(s.x[i]) << "' y2='" << y(s.high[i])
          << "' stroke='" << s.colour << "'/>\n";
    out << "<text x='" << legend_x << "' y='" << legend_y << "' fill='" << s.colour << "'>" << s.name << "</text>\n";
    if (one_row)
      legend_x += legend_width(s);
    else
      legend_y += 14;
  }
  out << "</svg>\n";
  return out.str();
}

}  // namespace meshlm
