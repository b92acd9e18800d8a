#include "eval/training_probe.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/svg_plot.hpp"
#include "eval/evaluator.hpp"

namespace meshlm {

namespace fs = std::filesystem;

namespace {

nlohmann::ordered_json to_json(const ProbeLine& l) {
  return {{"step", l.step},     {"hours", l.hours},           {"cd", l.cd},
          {"cd_lo", l.cd_lo},   {"cd_hi", l.cd_hi},           {"floor_cd", l.floor_cd},
          {"condition_accuracy", l.condition_accuracy}, {"samples", l.samples}, {"decoded", l.decoded}};
}

void write_probe_svg(const std::string& path, const std::vector<ProbeLine>& lines) {
  PlotSeries cd{"CD", "darkorange"}, floor{"floor", "gray"};
  cd.width = 2;
  floor.dashed = true;
  for (const ProbeLine& l : lines) {
    cd.x.push_back(l.hours);
    cd.y.push_back(100 * l.cd);
    // A probe of one shape has no interval: no bar.
    if (std::isfinite(l.cd_lo) && std::isfinite(l.cd_hi)) {
      cd.low.push_back(100 * l.cd_lo);
      cd.high.push_back(100 * l.cd_hi);
    } else {
      cd.low.push_back(100 * l.cd);
      cd.high.push_back(100 * l.cd);
    }
    floor.x.push_back(l.hours);
    floor.y.push_back(100 * l.floor_cd);
  }
  write_file_atomically(path, svg_line_plot("held-out CD x10^-2", "training hours", {cd, floor}));
}

// NaN (no decoded mesh, one sample's interval) is written as null.
double number_or_nan(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : std::nan("");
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

void run_probe(const ProbeRequest& r) {
  EvalOptions e;
  e.checkpoint = r.checkpoint;
  e.data = r.data;
  e.out = (fs::path(r.run_dir) / "probe" / ("step_" + std::to_string(r.step))).string();
  e.limit = r.shapes;
  e.samples = r.samples;
  e.condition_samples = r.samples;
  e.perplexity_batches = 1;
  e.threads = r.threads;
  e.progress = false;
  e.sampling.greedy = true;
  const EvalSummary s = run_evaluation(e);

  ProbeLine line;
  line.step = r.step;
  line.hours = r.train_seconds / 3600;
  line.cd = s.cd;
  const auto cd = s.intervals.find("cd");
  line.cd_lo = cd != s.intervals.end() ? cd->second.lo : std::nan("");
  line.cd_hi = cd != s.intervals.end() ? cd->second.hi : std::nan("");
  line.floor_cd = s.floor_cd;
  line.condition_accuracy = s.condition_accuracy;
  line.samples = s.samples;
  line.decoded = s.decoded;

  // A resumed run probes its steps again: the newer line replaces the older.
  const fs::path jsonl = fs::path(r.run_dir) / "probe.jsonl";
  std::vector<ProbeLine> lines;
  for (const ProbeLine& l : read_probe_lines(jsonl.string()))
    if (l.step < r.step) lines.push_back(l);
  lines.push_back(line);
  write_file_atomically(jsonl, [&](std::ostream& out) {
    for (const ProbeLine& l : lines) out << to_json(l).dump() << "\n";
  });
  write_probe_svg((fs::path(r.run_dir) / "probe.svg").string(), lines);
}

}  // namespace meshlm
