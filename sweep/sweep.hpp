// Ablation sweeps: variants of one base run, each trained and evaluated with
// the same data, model, steps and seed, collected into one table.
//
//   sweep:
//     base: ../train/tokenization-cpu.yaml   # a run config, relative to this file
//     out: sweeps-out/tokenization-cpu        # relative to the working folder
//     train: [train.steps=600]                # overrides for every variant
//     eval: {limit: 20, samples: 10000, faces_scale: 1.0, seed: 0, data: "", points: 0}
//     variants:
//       - {name: amt, train: [model.tokenizer=amt]}
//       - {name: scale-0.6, eval: {faces_scale: 0.6}}
//     reference:                             # optional: published numbers,
//       source: "MeshAnything V2, Table 2"   # printed under the sweep's rows
//       rows: [{name: AMT, cd: 2.348, s_ratio: 0.492}]
//
// Variants with the same train overrides share one training run (the
// face-count sweep trains once and evaluates five times). Each training and
// evaluation is a `meshlm train` / `meshlm eval` child process, so that its
// peak memory is measured and `--parallel K` can run K at once. A finished
// training (runs/<run>/done.json) or evaluation (its summary.json) is skipped
// on rerun; an interrupted training resumes from its newest checkpoint.
// SIGINT / SIGTERM to the sweep are passed on to its children (a training
// saves a checkpoint and exits), nothing new starts, and the sweep ends with
// an error; running it again resumes.
#pragma once

#include <algorithm>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace meshlm {

struct SweepEval {
  std::string data;  // default: the base run's train.eval_data
  long limit = 20;
  int samples = 10000;
  double faces_scale = 1.0;
  unsigned long seed = 0;
  bool greedy = false;
  int candidates = 1;  // samples per shape, the one nearest the input cloud kept (eval --candidates)
  int points = 0;    // encoder points per sample; 0: the run's train.points
  // A training split for the retrieval baseline beside the variant's row
  // ("train": the run's own train.train_data; "": none).
  std::string retrieval;
  // model.reference variants: which references eval takes (core/reference_pick.hpp).
  std::string reference = "nearest";
  std::string retrieval_fit = "none";  // core/reference_pick.hpp (eval --retrieval-fit)

  // The `eval:` mapping of a sweep or variant (core/settings_table.hpp).
  template <typename Config, typename F>
  static void for_each_setting(Config& c, F&& f) {
    f("", "data", c.data, "split to evaluate on (default: the run's train.eval_data)");
    f("", "limit", c.limit, "shapes evaluated");
    f("", "samples", c.samples, "surface samples per shape for CD");
    f("", "faces_scale", c.faces_scale, "the face-count condition times this");
    f("", "seed", c.seed, "sampling seed");
    f("", "greedy", c.greedy, "greedy decoding");
    f("", "candidates", c.candidates, "samples per shape, the one nearest the input cloud kept");
    f("", "points", c.points, "encoder points per sample (0: the run's train.points)");
    f("", "retrieval", c.retrieval, "training split of the retrieval row (train: the run's)");
    f("", "reference", c.reference, "model.reference: nearest, random or self references (eval --reference)");
    f("", "retrieval_fit", c.retrieval_fit, "none, or stretch: the retrieved mesh and the reference stretched to the input cloud");
  }
};

struct SweepVariant {
  std::string name;
  std::vector<std::string> train;  // overrides on top of the sweep's
  SweepEval eval;
  long train_steps = 0;       // resolved: a training that exits earlier was interrupted
  long train_max_tokens = 0;  // resolved train.max_tokens (0: steps alone end the run)
};

// A row of someone else's table, in the table's units (CD and ECD x 10^-2,
// as papers print them); a column left out stays blank.
struct SweepReferenceRow {
  static constexpr double kBlank = std::numeric_limits<double>::quiet_NaN();
  std::string name;
  double cd = kBlank, ecd = kBlank, nc = kBlank, num_v = kBlank, num_f = kBlank, v_ratio = kBlank, f_ratio = kBlank,
         s_ratio = kBlank, perplexity = kBlank;
};

struct SweepReference {
  std::string source;  // where the numbers come from, printed with them
  std::vector<SweepReferenceRow> rows;
};

struct SweepConfig {
  std::string source, base, out;
  std::vector<std::string> train;
  std::vector<SweepVariant> variants;
  SweepReference reference;

  // Validates the sweep and every variant's resolved run config.
  static SweepConfig from_file(const std::string& path);
};

struct SweepOptions {
  std::string config;
  std::string meshlm;  // the meshlm binary to run children with
  int parallel = 1;
  int threads = 0;     // per child; 0: cores / parallel
  bool quiet = false;
  // Only these variants (and the trainings they need) run; empty: all. The
  // tables still list every variant, with what exists of the others.
  std::vector<std::string> variants;
  bool chosen(const std::string& name) const {
    return variants.empty() || std::find(variants.begin(), variants.end(), name) != variants.end();
  }
};

struct SweepRow {
  std::string name, run, eval_data;
  double faces_scale = 1.0;
  bool ok = false;
  std::string error;
  double cd = 0, ecd = 0, nc = 0, num_v = 0, num_f = 0, v_ratio = 0, f_ratio = 0, s_ratio = 0, perplexity = 0;
  double condition_accuracy = 0;
  // 95% bootstrap intervals from the evaluation's summary.json ("ci95"), by
  // the summary's names (cd, condition_accuracy, ...), plain units.
  std::map<std::string, std::pair<double, double>> ci;
  // The ground truth against a resampling of itself, on this variant's eval set.
  double floor_cd = 0, floor_ecd = 0, floor_nc = 0;
  bool has_retrieval = false;  // the evaluation's retrieval row (summary.json "retrieval")
  double retrieval_cd = 0, retrieval_ecd = 0, retrieval_nc = 0, retrieval_num_f = 0, retrieval_f_ratio = 0;
  long decode_failures = 0, samples = 0;
  double train_seconds = 0, tokens_per_s = 0, train_peak_mb = 0, eval_seconds = 0, eval_peak_mb = 0;
  long steps = 0;  // the run's last logged step: the evaluation's step in TensorBoard
};

struct SweepResult {
  std::vector<SweepRow> rows;
  std::string table_md, table_csv;
  double wall_seconds = 0, child_seconds = 0;  // the difference is the sweep's own overhead
};

SweepResult run_sweep(const SweepOptions& options);

}  // namespace meshlm
