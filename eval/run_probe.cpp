#include "eval/run_probe.hpp"

#include <cmath>
#include <filesystem>

#include "core/atomic_file.hpp"
#include "core/probe_log.hpp"
#include "eval/evaluator.hpp"

namespace meshlm {

namespace fs = std::filesystem;

void run_probe(const ProbeRequest& r) {
  EvalOptions e;
  e.checkpoint = r.checkpoint;
  e.data = r.data;
  e.out = (fs::path(r.run_dir) / probe_folder_name(r.set) / ("step_" + std::to_string(r.step))).string();
  e.limit = r.shapes;
  e.samples = r.samples;
  e.condition_samples = r.samples;
  e.perplexity_batches = 1;
  e.threads = r.threads;
  e.progress = false;
  e.sampling.greedy = r.greedy;
  e.retrieval = r.retrieval;
  e.retrieval_fit = r.retrieval_fit;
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
  const fs::path jsonl = fs::path(r.run_dir) / (probe_folder_name(r.set) + ".jsonl");
  std::vector<ProbeLine> lines;
  for (const ProbeLine& l : read_probe_lines(jsonl.string()))
    if (l.step < r.step) lines.push_back(l);
  lines.push_back(line);
  write_probe_lines(jsonl.string(), lines);
  // Both sets on one plot where the run probes both.
  const fs::path seen = fs::path(r.run_dir) / (probe_folder_name("seen") + ".jsonl");
  std::vector<ProbeCurve> curves = {{"CD", read_probe_lines((fs::path(r.run_dir) / "probe.jsonl").string())}};
  if (fs::exists(seen)) {
    curves.front().name = "unseen";
    curves.push_back({"seen", read_probe_lines(seen.string())});
  }
  write_file_atomically(fs::path(r.run_dir) / "probe.svg", probe_svg(curves));
}

}  // namespace meshlm
