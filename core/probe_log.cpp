#include "core/probe_log.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/svg_plot.hpp"

namespace meshlm {

namespace {

// NaN (no decoded mesh, one sample's interval) is written as null.
double number_or_nan(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : std::nan("");
}

nlohmann::ordered_json to_json(const ProbeLine& l) {
  return {{"step", l.step},     {"hours", l.hours},           {"cd", l.cd},
          {"cd_lo", l.cd_lo},   {"cd_hi", l.cd_hi},           {"floor_cd", l.floor_cd},
          {"condition_accuracy", l.condition_accuracy}, {"samples", l.samples}, {"decoded", l.decoded}};
}

// Every probe of every curve with the same floor: they probed the same shapes alike.
bool same_floor(const std::vector<const ProbeCurve*>& curves) {
  for (const ProbeCurve* c : curves)
    for (const ProbeLine& l : c->lines)
      if (!(l.floor_cd == curves.front()->lines.front().floor_cd)) return false;
  return true;
}

}  // namespace

std::vector<ProbeLine> read_probe_lines(const std::string& path) {
  std::vector<ProbeLine> out;
  std::ifstream in(path);
  std::string text;
  while (std::getline(in, text)) {
    const auto j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object()) continue;
    ProbeLine l;
    l.step = j.value("step", 0L);
    l.hours = number_or_nan(j, "hours");
    l.cd = number_or_nan(j, "cd");
    l.cd_lo = number_or_nan(j, "cd_lo");
    l.cd_hi = number_or_nan(j, "cd_hi");
    l.floor_cd = number_or_nan(j, "floor_cd");
    l.condition_accuracy = number_or_nan(j, "condition_accuracy");
    l.samples = j.value("samples", 0L);
    l.decoded = j.value("decoded", 0L);
    out.push_back(l);
  }
  return out;
}

void write_probe_lines(const std::string& path, const std::vector<ProbeLine>& lines) {
  write_file_atomically(path, [&](std::ostream& out) {
    for (const ProbeLine& l : lines) out << to_json(l).dump() << "\n";
  });
}

std::string probe_svg(const std::vector<ProbeCurve>& curves) {
  static const char* const kColours[] = {"darkorange", "steelblue", "seagreen", "crimson", "purple", "saddlebrown"};
  std::vector<const ProbeCurve*> drawn;
  for (const ProbeCurve& c : curves)
    if (!c.lines.empty()) drawn.push_back(&c);
  const bool one_floor = !drawn.empty() && same_floor(drawn);
  std::vector<PlotSeries> series;
  // The hours all curves span, for the one floor.
  double first = drawn.empty() ? 0 : drawn.front()->lines.front().hours, last = first;
  for (std::size_t k = 0; k < drawn.size(); ++k) {
    const std::string colour = kColours[k % (sizeof kColours / sizeof *kColours)];
    PlotSeries cd{drawn[k]->name, colour}, floor{drawn[k]->name + " floor", colour};
    cd.width = 2;
    floor.dashed = true;
    for (const ProbeLine& l : drawn[k]->lines) {
      first = std::min(first, l.hours);
      last = std::max(last, l.hours);
      floor.x.push_back(l.hours);
      floor.y.push_back(100 * l.floor_cd);
      // A probe whose generations all failed to decode has no CD: no point.
      if (!std::isfinite(l.cd)) continue;
      cd.x.push_back(l.hours);
      cd.y.push_back(100 * l.cd);
      // A probe of one shape has no interval: no bar.
      const bool interval = std::isfinite(l.cd_lo) && std::isfinite(l.cd_hi);
      cd.low.push_back(100 * (interval ? l.cd_lo : l.cd));
      cd.high.push_back(100 * (interval ? l.cd_hi : l.cd));
    }
    series.push_back(cd);
    if (!one_floor) series.push_back(floor);
  }
  if (one_floor) {
    PlotSeries floor{"floor", "gray"};
    floor.dashed = true;
    floor.x = {first, last};
    floor.y.assign(2, 100 * drawn.front()->lines.front().floor_cd);
    series.push_back(floor);
  }
  return svg_line_plot("held-out CD x10^-2", "training hours", series);
}

}  // namespace meshlm
