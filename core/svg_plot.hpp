// A line plot as an SVG file a person opens without a notebook: loss.svg,
// probe.svg. Series share the axes; a series with low/high gets error bars.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace meshlm {

struct PlotSeries {
  PlotSeries(std::string name_, std::string colour_) : name(std::move(name_)), colour(std::move(colour_)) {}
  std::string name, colour;
  std::vector<double> x, y;
  std::vector<double> low, high;  // empty, or one interval per point
  double width = 1.5;
  bool dashed = false;
};

// The plot's SVG text; axes span every series' points (and intervals), the
// vertical one from 0 or below.
std::string svg_line_plot(const std::string& y_label, const std::string& x_label, const std::vector<PlotSeries>& series);

}  // namespace meshlm
