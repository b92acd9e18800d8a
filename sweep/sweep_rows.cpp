#include "sweep/sweep_rows.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/probe_log.hpp"
#include "core/tfevents.hpp"
#include "sweep/sweep_table.hpp"
#include "trainer/metrics_log.hpp"

namespace meshlm {

namespace fs = std::filesystem;

namespace {

double json_double(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}

}  // namespace

std::vector<SweepRow> collect_rows(const SweepConfig& c, const fs::path& out, const std::vector<std::string>& run_of_variant) {
  std::vector<SweepRow> rows;
  for (std::size_t i = 0; i < c.variants.size(); ++i) {
    SweepRow row;
    row.name = c.variants[i].name;
    row.run = run_of_variant[i];
    row.eval_data = c.variants[i].eval.data;
    row.faces_scale = c.variants[i].eval.faces_scale;
    const fs::path run_dir = out / "runs" / row.run, eval_dir = out / "variants" / row.name;
    // A missing file is a step not (yet) done, said without a source location:
    // the table shows it while the sweep runs.
    if (!fs::exists(run_dir / "done.json"))
      row.error = "not done: training (log " + (out / "runs" / (row.run + ".train.log")).string() + ")";
    else if (!fs::exists(eval_dir / "summary.json"))
      row.error = "not done: evaluation (log " + (out / "variants" / (row.name + ".eval.log")).string() + ")";
    if (!row.error.empty()) {
      rows.push_back(row);
      continue;
    }
    try {
      const nlohmann::json done = nlohmann::json::parse(std::ifstream(run_dir / "done.json"));
      const nlohmann::json s = nlohmann::json::parse(std::ifstream(eval_dir / "summary.json"));
      row.train_seconds = json_double(done, "seconds");
      row.train_peak_mb = json_double(done, "peak_mb");
      if (fs::exists(eval_dir / "eval_process.json")) {
        const nlohmann::json ep = nlohmann::json::parse(std::ifstream(eval_dir / "eval_process.json"));
        row.eval_seconds = json_double(ep, "seconds");
        row.eval_peak_mb = json_double(ep, "peak_mb");
      }
      double tps = 0;
      long n = 0;
      for (const auto& m : read_metrics((run_dir / "metrics.jsonl").string())) {
        row.steps = m.step;
        if (m.tokens_per_s > 0) {
          tps += m.tokens_per_s;
          ++n;
        }
      }
      row.tokens_per_s = n > 0 ? tps / static_cast<double>(n) : std::nan("");
      row.cd = json_double(s, "cd");
      row.ecd = json_double(s, "ecd");
      row.nc = json_double(s, "nc");
      row.num_v = json_double(s, "num_v");
      row.num_f = json_double(s, "num_f");
      row.v_ratio = json_double(s, "v_ratio");
      row.f_ratio = json_double(s, "f_ratio");
      row.s_ratio = json_double(s, "s_ratio");
      row.perplexity = json_double(s, "perplexity");
      row.condition_accuracy = json_double(s, "condition_accuracy");
      if (s.contains("ci95") && s["ci95"].is_object())
        for (const auto& [name, pair] : s["ci95"].items())
          if (pair.is_array() && pair.size() == 2 && pair[0].is_number() && pair[1].is_number())
            row.ci[name] = {pair[0].get<double>(), pair[1].get<double>()};
      if (s.contains("sampling_floor")) {
        row.floor_cd = json_double(s["sampling_floor"], "cd");
        row.floor_ecd = json_double(s["sampling_floor"], "ecd");
        row.floor_nc = json_double(s["sampling_floor"], "nc");
      }
      if (s.contains("retrieval") && s["retrieval"].is_object()) {
        const nlohmann::json& r = s["retrieval"];
        row.has_retrieval = true;
        row.retrieval_cd = json_double(r, "cd");
        row.retrieval_ecd = json_double(r, "ecd");
        row.retrieval_nc = json_double(r, "nc");
        row.retrieval_num_f = json_double(r, "num_f");
        row.retrieval_f_ratio = json_double(r, "f_ratio");
      }
      row.decode_failures = s.value("decode_failures", 0L);
      row.samples = s.value("samples", 0L);
      row.ok = true;
    } catch (const std::exception& e) {
      row.error = std::string("failed: ") + e.what();
    }
    rows.push_back(row);
  }
  return rows;
}

bool write_probe_comparison(const fs::path& out, const std::vector<SweepRow>& rows) {
  std::vector<ProbeCurve> curves;
  std::set<std::string> read;  // variants share runs: each run once
  for (const SweepRow& row : rows)
    if (!row.run.empty() && read.insert(row.run).second)
      curves.push_back({row.run, read_probe_lines((out / "runs" / row.run / "probe.jsonl").string())});
  bool probed = false;
  for (const ProbeCurve& c : curves) probed = probed || !c.lines.empty();
  if (!probed) return false;
  write_file_atomically(out / "probes.svg", probe_svg(curves));
  return true;
}

void write_tables(const SweepConfig& c, const fs::path& out, const std::vector<SweepRow>& rows, const std::string& footer) {
  const bool probes = write_probe_comparison(out, rows);
  write_file_atomically(out / "results.md",
                        sweep_table_markdown(rows, c.reference) + footer +
                            (probes ? "\nThe runs' probes (train.probe) side by side: probes.svg.\n" : ""));
  write_file_atomically(out / "results.csv", sweep_table_csv(rows));
  for (const SweepRow& row : rows)
    if (row.ok) write_eval_events((out / "variants" / row.name).string(), row);
}

std::vector<std::pair<std::string, double>> eval_scalars(const SweepRow& row) {
  std::vector<std::pair<std::string, double>> v = {
      {"eval/cd", row.cd},         {"eval/ecd", row.ecd},         {"eval/nc", row.nc},
      {"eval/f_ratio", row.f_ratio}, {"eval/s_ratio", row.s_ratio}, {"eval/condition_accuracy", row.condition_accuracy},
      {"eval/perplexity", row.perplexity}, {"eval/floor_cd", row.floor_cd}};
  if (row.has_retrieval) v.push_back({"eval/retrieval_cd", row.retrieval_cd});
  std::vector<std::pair<std::string, double>> finite;
  for (const auto& tv : v)
    if (std::isfinite(tv.second)) finite.push_back(tv);
  return finite;
}

void write_eval_events(const std::string& eval_dir, const SweepRow& row) {
  // One file per variant, replaced whole: the sweep rewrites its tables
  // after every job, and TensorBoard reads every file it finds.
  for (const auto& e : fs::directory_iterator(eval_dir))
    if (e.path().filename().string().rfind("events.out.tfevents.", 0) == 0) fs::remove(e.path());
  EventFileWriter events(eval_dir);
  events.scalars(row.steps, eval_scalars(row), wall_seconds());
  events.flush();
}

}  // namespace meshlm
