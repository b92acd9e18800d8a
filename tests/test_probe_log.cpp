// RUN/probe.jsonl and the plots drawn from it: a run's probe.svg, and a
// sweep's probes.svg with one curve per run.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "core/probe_log.hpp"
#include "core/svg_plot.hpp"
#include "tests/temp_dir.hpp"

using namespace meshlm;

namespace {

ProbeLine line(long step, double hours, double cd, double floor_cd) {
  ProbeLine l;
  l.step = step;
  l.hours = hours;
  l.cd = cd;
  l.cd_lo = cd * 0.8;
  l.cd_hi = cd * 1.2;
  l.floor_cd = floor_cd;
  l.condition_accuracy = 0.25;
  l.samples = 16;
  l.decoded = 16;
  return l;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("probe.jsonl: lines written are read back, a probe that decoded nothing as NaN, a cut line skipped",
          "[probe]") {
  test::TempDir dir;
  ProbeLine none = line(2000, 0.3, std::nan(""), 0.02);
  none.cd_lo = none.cd_hi = std::nan("");
  none.decoded = 0;
  write_probe_lines(dir.path("probe.jsonl"), {line(1000, 0.15, 0.4, 0.02), none});
  const std::string text = test::slurp(dir.path("probe.jsonl"));
  CHECK(count(text, "null") == 3);  // cd, cd_lo, cd_hi of the second line
  dir.file("probe.jsonl", text + "{\"step\":3000,\"hours\":0.4");  // a crash mid-line

  const std::vector<ProbeLine> lines = read_probe_lines(dir.path("probe.jsonl"));
  REQUIRE(lines.size() == 2);
  CHECK(lines[0].step == 1000);
  CHECK(lines[0].hours == 0.15);
  CHECK(lines[0].cd == 0.4);
  CHECK(lines[0].cd_lo == 0.4 * 0.8);
  CHECK(lines[0].floor_cd == 0.02);
  CHECK(lines[0].condition_accuracy == 0.25);
  CHECK(lines[0].samples == 16);
  CHECK(lines[1].step == 2000);
  CHECK(std::isnan(lines[1].cd));
  CHECK(lines[1].decoded == 0);
  CHECK(read_probe_lines(dir.path("no-such-file.jsonl")).empty());
}

TEST_CASE("probe_svg: a curve per run with a dot per scored probe, one grey floor where the floors agree", "[probe]") {
  const std::vector<ProbeLine> a = {line(1000, 0.1, 0.4, 0.02), line(2000, 0.2, 0.3, 0.02)};
  std::vector<ProbeLine> b = {line(1000, 0.15, 0.5, 0.02), line(2000, 0.3, std::nan(""), 0.02),
                              line(3000, 0.45, 0.2, 0.02)};
  const std::string svg = probe_svg({{"frozen-unseen", a}, {"scratch-unseen", b}, {"not-started", {}}});
  CHECK(count(svg, ">frozen-unseen</text>") == 1);
  CHECK(count(svg, ">scratch-unseen</text>") == 1);
  CHECK(count(svg, "not-started") == 0);
  CHECK(count(svg, ">floor</text>") == 1);
  CHECK(count(svg, "<circle") == 4);  // the probe without a CD has no dot
  CHECK(count(svg, "nan") == 0);
  CHECK(count(svg, "training hours 0.45") == 1);

  b[0].floor_cd = 0.03;  // another set of shapes: each run its own floor
  const std::string apart = probe_svg({{"frozen-unseen", a}, {"scratch-unseen", b}});
  CHECK(count(apart, ">frozen-unseen floor</text>") == 1);
  CHECK(count(apart, ">scratch-unseen floor</text>") == 1);
  CHECK(count(apart, ">floor</text>") == 0);
}

TEST_CASE("svg_line_plot: legend entries do not overlap, in a row beside the axis label or else in a column",
          "[probe][svg]") {
  // The x of each legend entry and its y, in the order drawn.
  auto legend = [](const std::string& svg) {
    std::vector<std::pair<double, double>> at;
    for (std::size_t p = svg.find("<text x='"); p != std::string::npos; p = svg.find("<text x='", p + 1)) {
      if (svg.find("fill=", p) > svg.find("</text>", p)) continue;  // the axis labels have no colour
      const double x = std::stod(svg.substr(p + 9));
      const double y = std::stod(svg.substr(svg.find("y='", p) + 3));
      at.push_back({x, y});
    }
    return at;
  };
  auto series = [](const std::vector<std::string>& names) {
    std::vector<PlotSeries> s;
    for (const std::string& n : names) {
      s.emplace_back(n, "black");
      s.back().x = {0, 1};
      s.back().y = {1, 2};
    }
    return s;
  };
  const auto row = legend(svg_line_plot("CD", "hours", series({"frozen-unseen", "floor"})));
  REQUIRE(row.size() == 2);
  CHECK(row[0].second == row[1].second);
  CHECK(row[1].first - row[0].first >= 7.0 * 13);  // "frozen-unseen" is 13 characters
  const auto column = legend(svg_line_plot(
      "held-out CD x10^-2", "hours", series({"frozen-unseen", "scratch-unseen", "finetuned-unseen", "floor"})));
  REQUIRE(column.size() == 4);
  for (std::size_t k = 1; k < column.size(); ++k) {
    CHECK(column[k].first == column[0].first);
    CHECK(column[k].second >= column[k - 1].second + 12);
  }
}
