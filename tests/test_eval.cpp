// Checkpoint evaluation and sweeps on a tiny trained model.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include <signal.h>

#include "core/checkpoint_folder.hpp"
#include "core/child_process.hpp"
#include "core/error.hpp"
#include "core/number_format.hpp"
#include "core/probe_log.hpp"
#include "data/dataset.hpp"
#include "eval/evaluator.hpp"
#include "eval/summary_compare.hpp"
#include "sweep/sweep.hpp"
#include "sweep/sweep_rows.hpp"
#include "sweep/sweep_table.hpp"
#include "tests/capture_stdout.hpp"
#include "tests/fill_disk.hpp"
#include "tests/read_events.hpp"
#include "tests/temp_dir.hpp"
#include "tests/tiny_run.hpp"
#include "trainer/trainer.hpp"

using namespace meshlm;
using test::TempDir;
using test::lines_of;
using test::slurp;

namespace fs = std::filesystem;

namespace {

// Options for running `config` with the meshlm binary under test, silently.
SweepOptions quiet_sweep(const std::string& config) {
  SweepOptions o;
  o.config = config;
  o.meshlm = MESHLM_BINARY;
  o.quiet = true;
  return o;
}

// The tiny run's data and config in `dir`, and a sweep of it writing into
// dir/out with `body` (train, eval and variants); returns the sweep's path.
std::string tiny_sweep(TempDir& dir, const std::string& body) {
  test::prepare_data(dir);
  test::write_config(dir);
  return dir.file("sweep.yaml", "sweep:\n  base: run.yaml\n  out: " + dir.path("out") + "\n" + body);
}

}  // namespace

TEST_CASE("meshlm eval --retrieval: the lookup row beside the generations, in every output", "[eval][retrieval]") {
  TempDir dir;
  test::trained_tiny_run(dir);
  EvalOptions o;
  o.checkpoint = dir.path("run");
  o.data = dir.path("data/train.h5");  // seen shapes: each one's own mesh is in the index
  o.out = dir.path("eval");
  o.samples = 500;
  o.limit = 3;
  o.progress = false;
  o.sampling.max_tokens = 60;
  o.retrieval = dir.path("data/train.h5");
  o.retrieval_points = 128;
  const EvalSummary s = run_evaluation(o);
  REQUIRE(s.has_retrieval);
  for (const auto& r : s.rows) {
    INFO(r.uid);
    CHECK(r.has_retrieval);
    CHECK(r.retrieved_uid == r.uid);  // the lookup finds the shape itself
    CHECK(r.retrieval.cd < 3 * r.floor.cd);
    if (r.decoded) CHECK(!r.nearest_train_uid.empty());
    if (r.decoded) CHECK(r.metrics.cd == Approx(r.metrics.cd_precision + r.metrics.cd_completeness));
    CHECK(r.retrieval.cd == Approx(r.retrieval.cd_precision + r.retrieval.cd_completeness));
    // Seen shapes: the retrieved mesh is the truth itself, so the two agree.
    CHECK(r.retrieval_near_misses == Approx(r.gt_near_misses));
    CHECK(r.retrieval_boundary_edges == Approx(r.gt_boundary_edges));
    CHECK(r.gt_boundary_edges >= 0.0);
    CHECK(r.gt_boundary_edges <= 1.0);
  }
  CHECK(s.paired_retrieval.shapes == 3);
  CHECK(s.paired_retrieval.difference.n == s.decoded);
  CHECK(s.paired_retrieval.wins <= s.decoded);
  const nlohmann::json j = nlohmann::json::parse(slurp(dir.path("eval/summary.json")));
  CHECK(j["retrieval"]["paired"]["shapes"].get<long>() == 3);
  CHECK(j["connectivity"].contains("gt_near_misses"));
  CHECK(j["retrieval"].contains("cd_completeness"));
  CHECK_THAT(slurp(dir.path("eval/summary.md")), Catch::Contains("Per shape against retrieval: the generation wins on "));
  CHECK_THAT(slurp(dir.path("eval/samples.csv")), Catch::Contains(",retrieval_near_misses,"));
  REQUIRE(j.contains("retrieval"));
  CHECK(j["retrieval"]["cd"].get<double>() == Approx(s.retrieval_cd));
  CHECK(j["ci95"].contains("retrieval_cd"));
  CHECK_THAT(slurp(dir.path("eval/summary.md")), Catch::Contains("| retrieval"));
  CHECK_THAT(slurp(dir.path("eval/report.html")), Catch::Contains("data-mesh='ret0'"));
  CHECK_THAT(slurp(dir.path("eval/samples.csv")), Catch::Contains("retrieved_uid"));
  CHECK_THAT(compare_evaluations({{"tiny", dir.path("eval")}}), Catch::Contains("| tiny: retrieval | "));
  // generate takes the run folder, and a training mesh file feeds its training points.
  {
    std::vector<ChildProcess> child{spawn_child({MESHLM_BINARY, "generate", "--checkpoint", dir.path("run"), "--mesh",
                                                 dir.path("assets/s0.obj"), "--max-tokens", "40", "--out", dir.path("g.obj")},
                                                dir.path("generate.log"))};
    wait_any(&child);
    const std::string log = slurp(dir.path("generate.log"));
    INFO(log);
    // Past loading and sampling (an untrained model may emit tokens that do not decode).
    CHECK_THAT(log, Catch::Contains("generated ") && !Catch::Contains("Is a directory"));
  }
  // A missing training split fails before the output folder is made.
  o.retrieval = dir.path("missing.h5");
  o.out = dir.path("eval2");
  CHECK_THROWS_WITH(run_evaluation(o), Catch::Contains("missing.h5"));
  CHECK_FALSE(fs::exists(dir.path("eval2")));
}

TEST_CASE("meshlm eval: generations, metrics, failures counted, a report", "[eval]") {
  TempDir dir;
  test::prepare_data(dir);
  const std::string config = test::write_config(dir);
  run_training({config, dir.path("run"), false, {"train.steps=6"}, true, 0});

  EvalOptions o;
  o.checkpoint = dir.path("run");  // a run folder: its newest checkpoint
  o.data = dir.path("data/eval.h5");
  o.out = dir.path("eval");
  o.samples = 500;
  o.points = 128;
  o.progress = false;
  o.sampling.max_tokens = 60;  // short: some generations end at the limit
  // An earlier evaluation's files in --out (a shape this one does not have,
  // and the half-written folder of a run that died) are gone afterwards.
  dir.file("eval/meshes/old_shape_41.gen.obj", "v 0 0 0\n");
  dir.file("eval.tmp/meshes/half_0.gen.obj", "v 0 0 0\n");
  const EvalSummary s = run_evaluation(o);
  CHECK_FALSE(fs::exists(dir.path("eval/meshes/old_shape_41.gen.obj")));
  CHECK_FALSE(fs::exists(dir.path("eval.tmp")));
  CHECK(fs::exists(dir.path("eval/summary.json")));
  REQUIRE(s.samples == DatasetReader(o.data).size());
  REQUIRE(s.samples >= 1);
  CHECK(s.decoded + s.decode_failures == s.samples);
  CHECK(s.s_ratio > 0.3);
  CHECK(s.s_ratio < 1.0);
  CHECK(std::isfinite(s.perplexity));
  CHECK(s.perplexity > 1.0);
  CHECK(std::isfinite(s.floor_cd));
  for (const auto& r : s.rows) {
    CHECK(!r.status.empty());
    if (r.decoded) CHECK(r.metrics.cd > 0);
    else CHECK(!r.decode_error.empty());
  }
  const nlohmann::json j = nlohmann::json::parse(slurp(dir.path("eval/summary.json")));
  for (const char* key : {"cd", "ecd", "nc", "num_v", "num_f", "v_ratio", "f_ratio", "s_ratio", "perplexity",
                          "decode_failures", "samples"})
    CHECK(j.contains(key));
  CHECK(j["samples"] == s.samples);
  // Condition accuracy and the intervals of the means.
  REQUIRE(j.contains("condition_accuracy"));
  CHECK(j["condition_accuracy"].get<double>() >= 0.0);
  CHECK(j["condition_accuracy"].get<double>() <= 1.0);
  for (const char* key : {"cd", "nc", "f_ratio", "s_ratio", "condition_accuracy", "floor_cd"}) {
    INFO(key);
    REQUIRE(j["ci95"].contains(key));
    CHECK(j["ci95"][key].size() == 2);
  }
  CHECK(j["bootstrap"]["resamples"] == o.bootstrap.resamples);
  CHECK(j["condition"]["samples"] == o.condition_samples);
  CHECK(j["points"] == 128);  // o.points 128; with 0 it is the run's train.points (also 128)
  // Generated together (the default batch) or one at a time: sample i draws
  // with seed + i either way, so the samples are the same.
  REQUIRE(o.batch > 1);
  CHECK(j["generation"]["batch"] == o.batch);
  CHECK(j["generation"]["tokens_per_s"].get<double>() > 0);
  EvalOptions single = o;
  single.batch = 1;
  single.out = dir.path("eval-single");
  single.progress = true;  // a line per sample with the time left
  EvalSummary s1;
  const std::string printed = test::capture_stdout(dir.path("eval-single.log"), [&] { s1 = run_evaluation(single); });
  CHECK(lines_of(dir.path("eval-single.log")) == static_cast<long>(s.rows.size()));
  CHECK_THAT(printed, Catch::Contains("[1/" + std::to_string(s.rows.size()) + "]") && Catch::Contains("ETA 0 s\n"));
  REQUIRE(s1.rows.size() == s.rows.size());
  for (std::size_t i = 0; i < s.rows.size(); ++i) {
    INFO("sample " << i);
    CHECK(s1.rows[i].generated_tokens == s.rows[i].generated_tokens);
    CHECK(s1.rows[i].status == s.rows[i].status);
    CHECK(s1.rows[i].first_difference == s.rows[i].first_difference);
  }
  CHECK(s1.generated_tokens == s.generated_tokens);
  const std::string table = compare_evaluations({{"tiny", dir.path("eval")}});
  CHECK_THAT(table, Catch::Contains("| tiny | " + std::to_string(s.samples) + " | "));
  CHECK_THROWS_WITH(compare_evaluations({{"x", dir.path("nowhere")}}), Catch::Contains("nowhere/summary.json"));
  CHECK(training_points(dir.path("run"), 7) == 128);
  CHECK(training_points(latest_checkpoint(dir.path("run")), 7) == 128);
  CHECK(training_points(dir.path("elsewhere.safetensors"), 7) == 7);
  for (const auto& r : s.rows)
    if (r.decoded) CHECK(!r.nearest_uid.empty());
  CHECK_THAT(slurp(dir.path("eval/samples.csv")), Catch::Contains("nearest_uid"));
  long exact = 0, first_wrong = 0;
  for (const auto& r : s.rows) {
    CHECK(r.first_difference >= -1);  // every tiny ground truth is encodable
    CHECK(r.first_difference <= r.generated_tokens);
    exact += r.first_difference == -1;
    first_wrong += r.first_difference == 0;
  }
  CHECK(j["exact"] == exact);
  CHECK(j["first_token_wrong"] == first_wrong);
  CHECK_THAT(slurp(dir.path("eval/samples.csv")), Catch::Contains("condition_correct,first_difference"));
  CHECK_THAT(slurp(dir.path("eval/summary.md")), Catch::Contains("Condition accuracy"));
  CHECK(j["failures"].size() == static_cast<std::size_t>(s.decode_failures));
  CHECK(lines_of(dir.path("eval/samples.csv")) == 1 + s.samples);  // header + one per sample
  CHECK(slurp(dir.path("eval/summary.md")).find("S_Ratio") != std::string::npos);
  const std::string html = slurp(dir.path("eval/report.html"));
  CHECK(html.find("<canvas") != std::string::npos);
  CHECK(html.find("http") == std::string::npos);  // nothing to download: works offline
  CHECK(fs::exists(dir.path("eval/meshes")));

  // Bad input: more points or tokens than the data and the model hold, a
  // missing eval set, a corrupt checkpoint.
  EvalOptions too_many = o;
  too_many.points = 100000;
  CHECK_THROWS_WITH(run_evaluation(too_many), Catch::Contains("--num-points 100000") && Catch::Contains("eval.h5"));
  too_many = o;
  too_many.sampling.max_tokens = 1000000;
  CHECK_THROWS_WITH(run_evaluation(too_many), Catch::Contains("--max-tokens 1000000 is beyond the model's positions"));
  o.data = dir.path("data/none.h5");
  CHECK_THROWS_WITH(run_evaluation(o), Catch::Contains("none.h5"));
  o.data = dir.path("data/eval.h5");
  const std::string ckpt = latest_checkpoint(dir.path("run"));
  { std::ofstream(ckpt + "/model.safetensors", std::ios::app) << "garbage"; }
  o.checkpoint = ckpt;
  CHECK_THROWS_WITH(run_evaluation(o), Catch::Contains("model.safetensors"));
}

// Two batches (16 rows, then the rest), whose rows end at different steps:
// a row that ends early leaves the batch while the others go on, and every
// sample must still draw what it draws alone.
TEST_CASE("eval --batch 16 gives the samples of --batch 1 on 17+ shapes whose generations end at different steps",
          "[eval][batch]") {
  TempDir dir;
  test::prepare_data(dir, 22);
  const std::string config = test::write_config(dir);
  run_training({config, dir.path("run"), false, {"train.steps=30", "train.eval_every=1000"}, true, 0});
  EvalOptions o;
  o.checkpoint = dir.path("run");
  o.data = dir.path("data/train.h5");
  o.samples = 200;
  o.points = 128;
  o.progress = false;
  o.sampling.max_tokens = 150;
  o.batch = 16;
  o.out = dir.path("batched");
  const EvalSummary batched = run_evaluation(o);
  o.batch = 1;
  o.out = dir.path("single");
  const EvalSummary single = run_evaluation(o);
  REQUIRE(batched.rows.size() >= 17);
  REQUIRE(single.rows.size() == batched.rows.size());
  std::set<long> lengths;
  for (std::size_t i = 0; i < batched.rows.size(); ++i) {
    INFO("sample " << i);
    lengths.insert(batched.rows[i].generated_tokens);
    CHECK(single.rows[i].generated_tokens == batched.rows[i].generated_tokens);
    CHECK(single.rows[i].status == batched.rows[i].status);
    CHECK(single.rows[i].first_difference == batched.rows[i].first_difference);
    if (batched.rows[i].decoded) CHECK(single.rows[i].metrics.cd == batched.rows[i].metrics.cd);
  }
  INFO(lengths.size() << " distinct generation lengths");
  CHECK(lengths.size() >= 4);
}

TEST_CASE("first_difference: where a generation leaves its ground truth", "[eval]") {
  CHECK(first_difference({1, 2, 3}, {1, 2, 3}) == -1);
  CHECK(first_difference({9, 2, 3}, {1, 2, 3}) == 0);
  CHECK(first_difference({1, 2, 4}, {1, 2, 3}) == 2);
  CHECK(first_difference({1, 2}, {1, 2, 3}) == 2);        // stopped early
  CHECK(first_difference({1, 2, 3, 4}, {1, 2, 3}) == 3);  // went on past the end
  CHECK(first_difference({}, {1}) == 0);
  CHECK(first_difference({1, 2}, {}) == -2);  // not encodable
}

TEST_CASE("meshlm sweep: variants trained and evaluated, shared runs, reruns skip", "[eval][sweep]") {
  TempDir dir;
  test::prepare_data(dir);
  const std::string base = test::write_config(dir);
  const std::string sweep = dir.file(
      "sweep.yaml",
      "sweep:\n  base: run.yaml\n  out: " + dir.path("out") +
          "\n  train: [train.steps=4, train.eval_every=2]\n"
          "  eval: {limit: 1, samples: 300}\n"
          "  variants:\n"
          "    - {name: amt, train: [model.tokenizer=amt]}\n"
          "    - {name: naive, train: [model.tokenizer=naive, model.max_seq_ratio=1.0, loader.max_seq_ratio=1.01]}\n"
          "    - {name: amt-greedy, train: [model.tokenizer=amt], eval: {greedy: true}}\n"
          "  reference:\n    source: the paper's table\n"
          "    rows: [{name: Paper AMT, cd: 2.348, s_ratio: 0.492}]\n");
  (void)base;
  SweepOptions o = quiet_sweep(sweep);
  o.quiet = false;  // its progress lines, with the jobs done and the time left
  SweepResult r;
  const std::string printed = test::capture_stdout(dir.path("sweep.log"), [&] { r = run_sweep(o); });
  o.quiet = true;
  CHECK_THAT(printed, Catch::Contains("[1 of 5 jobs done]") && Catch::Contains("jobs done, ETA ") &&
                          Catch::Contains("[5 of 5 jobs done]"));
  REQUIRE(r.rows.size() == 3);
  for (const auto& row : r.rows) {
    INFO(row.name << ": " << row.error);
    CHECK(row.ok);
    CHECK(row.train_seconds > 0);
    CHECK(row.train_peak_mb > 0);
    CHECK(std::isfinite(row.perplexity));  // naive too: its ratio 1 must not empty the split
  }
  CHECK(r.rows[0].run == r.rows[2].run);  // same train overrides: one run
  CHECK(r.rows[0].s_ratio < r.rows[1].s_ratio);  // AMT compresses, naive does not
  CHECK(r.rows[1].s_ratio == Approx(1.0));
  CHECK(lines_of(dir.path("out/results.csv")) == 4);
  // Each variant's evaluation in TensorBoard, at its run's last step.
  for (const auto& row : r.rows) {
    INFO(row.name);
    const auto files = test::event_files(dir.path("out/variants/" + row.name));
    REQUIRE(files.size() == 1);
    const auto events = test::read_events(files[0]);
    REQUIRE(events.size() == 2);
    CHECK(events[1]["step"] == 4);
    CHECK(events[1]["values"]["eval/cd"].get<double>() == Approx(row.cd).epsilon(1e-6));
    CHECK(events[1]["values"]["eval/condition_accuracy"].get<double>() == Approx(row.condition_accuracy).epsilon(1e-6));
  }
  // The floor row (all three variants evaluate the same meshes) and the
  // reference row with its blank columns, under the variants.
  const std::string md = slurp(dir.path("out/results.md"));
  CHECK(r.rows[0].floor_cd > 0);
  CHECK(r.rows[0].floor_cd == r.rows[1].floor_cd);
  const std::string floor_row = "| sampling floor (ground truth vs itself) | " + format_fixed(r.rows[0].floor_cd * 100) + " |";
  CHECK_THAT(md, Catch::Contains(floor_row));
  CHECK_THAT(md, Catch::Contains("| *reference:* Paper AMT | 2.348 |  |  |  |  |  |  | 0.492 |  |"));
  CHECK_THAT(md, Catch::Contains("Reference rows: the paper's table"));
  CHECK(md.find("amt-greedy") < md.find("sampling floor"));
  CHECK(md.find("sampling floor") < md.find("*reference:*"));
  CHECK(!fs::exists(dir.path("out/runs/amt-greedy")));
  CHECK(!fs::exists(dir.path("out/probes.svg")));  // no run probed
  CHECK(md.find("probes.svg") == std::string::npos);

  // A rerun finds everything done and starts nothing.
  const SweepResult again = run_sweep(o);
  CHECK(again.child_seconds == 0.0);
  CHECK(again.rows[1].cd == r.rows[1].cd);

  // A finished run of another length is not taken for this sweep's.
  const std::string longer = dir.file("longer.yaml", slurp(sweep).replace(slurp(sweep).find("train.steps=4"), 13, "train.steps=6"));
  o.config = longer;
  CHECK_THROWS_WITH(run_sweep(o), Catch::Contains("finished with 4 steps") && Catch::Contains("asks for 6"));

  // A misspelt key in a variant is refused before anything runs.
  const std::string bad = dir.file("bad.yaml", "sweep:\n  base: run.yaml\n  out: " + dir.path("out2") +
                                                   "\n  variants:\n    - {name: x, train: [train.stpes=3]}\n");
  o.config = bad;
  CHECK_THROWS_WITH(run_sweep(o), Catch::Contains("stpes"));
  CHECK(!fs::exists(dir.path("out2/runs/x")));
  // So is a misspelt column of a reference row, and reference rows without a source.
  const std::string head = "sweep:\n  base: run.yaml\n  out: " + dir.path("out2") + "\n  variants:\n    - {name: x}\n";
  o.config = dir.file("bad_ref.yaml", head + "  reference: {source: s, rows: [{name: p, cdd: 1}]}\n");
  CHECK_THROWS_WITH(run_sweep(o), Catch::Contains("cdd"));
  o.config = dir.file("no_source.yaml", head + "  reference: {rows: [{name: p, cd: 1}]}\n");
  CHECK_THROWS_WITH(run_sweep(o), Catch::Contains("source"));
  CHECK(!fs::exists(dir.path("out2/runs/x")));
}

TEST_CASE("meshlm sweep --variants: only the named variants and the trainings they need run", "[eval][sweep]") {
  TempDir dir;
  // "late-greedy" shares "early"'s training, which is named after "early".
  const std::string sweep = tiny_sweep(dir,
                                       "  train: [train.steps=3]\n  eval: {limit: 1, samples: 200}\n"
                                       "  variants:\n"
                                       "    - {name: early, train: [train.lr=0.001]}\n"
                                       "    - {name: other, train: [train.lr=0.002]}\n"
                                       "    - {name: late-greedy, train: [train.lr=0.001], eval: {greedy: true}}\n");
  const std::string out = dir.path("out");
  SweepOptions o = quiet_sweep(sweep);
  o.variants = {"nope"};
  CHECK_THROWS_WITH(run_sweep(o), Catch::Contains("no variant named 'nope'") && Catch::Contains("early, other, late-greedy"));
  CHECK(!fs::exists(out + "/runs/early"));

  o.variants = {"late-greedy"};
  const SweepResult r = run_sweep(o);  // the others left out are not failures
  REQUIRE(r.rows.size() == 3);
  CHECK(fs::exists(out + "/runs/early/done.json"));
  CHECK(!fs::exists(out + "/variants/early"));
  CHECK(!fs::exists(out + "/runs/other"));
  CHECK(r.rows[2].ok);
  CHECK(!r.rows[0].ok);
  CHECK_THAT(r.rows[0].error, Catch::Contains("not done: evaluation"));
  CHECK_THAT(r.rows[1].error, Catch::Contains("not done: training"));
  CHECK_THAT(slurp(out + "/results.md"), Catch::Contains("late-greedy"));

  // All of it: only what is missing runs, and nothing is left undone.
  o.variants.clear();
  const SweepResult all = run_sweep(o);
  for (const auto& row : all.rows) CHECK(row.ok);
  CHECK(all.rows[2].cd == r.rows[2].cd);
}

TEST_CASE("sweep probes.svg: the probe curve of each run once, in the rows' order, only of runs that probed",
          "[eval][sweep][probe]") {
  TempDir dir;
  const fs::path out = dir.path("out");
  auto probed = [&](const std::string& run, double cd) {
    ProbeLine l;
    l.step = 1000;
    l.hours = 0.2;
    l.cd = l.cd_lo = l.cd_hi = cd;
    l.floor_cd = 0.02;
    write_probe_lines(dir.file("out/runs/" + run + "/probe.jsonl", ""), {l});
  };
  auto row = [](const std::string& name, const std::string& run) {
    SweepRow r;
    r.name = name;
    r.run = run;
    return r;
  };
  const std::vector<SweepRow> rows = {row("frozen-unseen", "frozen-unseen"), row("frozen-seen", "frozen-unseen"),
                                      row("scratch-unseen", "scratch-unseen"), row("finetuned-unseen", "finetuned-unseen")};
  CHECK_FALSE(write_probe_comparison(out, rows));
  CHECK(!fs::exists(out / "probes.svg"));

  probed("scratch-unseen", 0.5);
  probed("frozen-unseen", 0.3);
  REQUIRE(write_probe_comparison(out, rows));
  const std::string svg = slurp(out / "probes.svg");
  CHECK(svg.find(">frozen-unseen</text>") != std::string::npos);
  CHECK(svg.find(">frozen-unseen</text>") == svg.rfind(">frozen-unseen</text>"));
  CHECK(svg.find(">frozen-unseen</text>") < svg.find(">scratch-unseen</text>"));
  CHECK(svg.find("finetuned") == std::string::npos);  // not started: no curve
}

TEST_CASE("sweep table: intervals in the cells, differences larger than them listed", "[eval][sweep]") {
  const auto row = [](const std::string& name, const std::string& data, double cd, double lo, double hi, double acc) {
    SweepRow r;
    r.name = name;
    r.eval_data = data;
    r.ok = true;
    r.cd = cd;
    r.condition_accuracy = acc;
    r.ci["cd"] = {lo, hi};
    r.ci["condition_accuracy"] = {acc - 0.05, acc + 0.05};
    return r;
  };
  const std::vector<SweepRow> rows = {row("amt", "seen.h5", 0.020, 0.018, 0.022, 0.9),
                                      row("naive", "seen.h5", 0.050, 0.045, 0.055, 0.88),
                                      row("unsort", "seen.h5", 0.021, 0.017, 0.030, 0.5),
                                      row("amt-unseen", "unseen.h5", 0.300, 0.290, 0.310, 0.1)};
  const std::string md = sweep_table_markdown(rows, {});
  CHECK_THAT(md, Catch::Contains("| amt | 2.000 [1.800, 2.200] |"));
  CHECK_THAT(md, Catch::Contains("Differences larger than their intervals"));
  CHECK_THAT(md, Catch::Contains("amt 2.000 vs naive 5.000"));      // CD: apart
  CHECK_THAT(md, Catch::Contains("unsort 2.100 vs naive 5.000"));
  CHECK(md.find("amt 2.000 vs unsort") == std::string::npos);         // overlapping: noise
  CHECK_THAT(md, Catch::Contains("amt 0.900 vs unsort 0.500"));      // accuracy: apart
  CHECK(md.find("amt-unseen 30") == std::string::npos);               // other data: not compared
  CHECK(md.find("vs amt-unseen") == std::string::npos);
}

namespace {
// Processes whose command line mentions `text` (the sweep's children).
int processes_mentioning(const std::string& text) {
  int n = 0;
  for (const auto& e : fs::directory_iterator("/proc")) {
    std::ifstream in(e.path() / "cmdline");
    std::string cmd(std::istreambuf_iterator<char>(in), {});
    std::replace(cmd.begin(), cmd.end(), '\0', ' ');
    if (cmd.find(text) != std::string::npos && cmd.find("meshlm") != std::string::npos) ++n;
  }
  return n;
}
}  // namespace

TEST_CASE("meshlm sweep: SIGTERM stops the children with a checkpoint, the rerun resumes", "[eval][sweep]") {
  TempDir dir;
  const std::string sweep = tiny_sweep(dir, "  train: [train.steps=150, train.log_every=1]\n"
                                            "  eval: {limit: 1, samples: 200}\n"
                                            "  variants:\n    - {name: amt}\n");
  const std::string out = dir.path("out");
  const ChildProcess child = spawn_child({MESHLM_BINARY, "sweep", "--config", sweep}, dir.path("sweep.log"));
  std::vector<ChildProcess> children{child};
  const std::string metrics = out + "/runs/amt/metrics.jsonl";
  // Up to 3 minutes: a loaded machine (another training beside it) takes over one to start.
  for (int i = 0; i < 1800 && lines_of(metrics) < 3; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  REQUIRE(lines_of(metrics) >= 3);
  REQUIRE(kill(child.pid, SIGTERM) == 0);
  const ChildExit e = wait_any(&children);
  CHECK(e.exit_code != 0);
  CHECK_THAT(slurp(dir.path("sweep.log")), Catch::Contains("interrupted by a signal"));
  // The training was told, saved where it was and ended with the sweep; it is not marked done.
  CHECK(processes_mentioning(out + "/runs/amt") == 0);
  const std::string last = latest_checkpoint(out + "/runs/amt");
  REQUIRE(!last.empty());
  CHECK(checkpoint_step(last) < 150);
  CHECK(!fs::exists(out + "/runs/amt/done.json"));
  CHECK(!fs::exists(out + "/variants/amt/summary.json"));

  // Running it again resumes the training (no step logged twice) and finishes.
  const SweepResult r = run_sweep(quiet_sweep(sweep));
  REQUIRE(r.rows.size() == 1);
  CHECK(r.rows[0].ok);
  CHECK(checkpoint_step(latest_checkpoint(out + "/runs/amt")) == 150);
  std::vector<long> steps;
  for (const auto& m : read_metrics(metrics)) steps.push_back(m.step);
  CHECK(steps.back() == 150);
  CHECK(std::adjacent_find(steps.begin(), steps.end(), [](long a, long b) { return b <= a; }) == steps.end());
}

// Hidden: tests/run_or_skip.sh smallfs, with a small tmpfs to fill.
TEST_CASE("eval onto a disk that fills up fails by name, the rerun after freeing space writes the same meshes", "[.][smallfs]") {
  const std::string small = test::small_fs();
  TempDir dir;
  test::prepare_data(dir);
  run_training({test::write_config(dir), dir.path("run"), false, {"train.steps=4"}, true, 0});
  EvalOptions o;
  o.checkpoint = dir.path("run");
  o.data = dir.path("data/eval.h5");
  o.out = dir.path("uninterrupted");
  o.samples = 500;
  o.progress = false;
  o.sampling.max_tokens = 60;
  const EvalSummary want = run_evaluation(o);
  o.out = small + "/eval";
  test::fill_leaving(small + "/filler", 8192);
  CHECK_THROWS_WITH(run_evaluation(o), Catch::Contains(o.out) && Catch::Contains("MB free in"));
  fs::remove(small + "/filler");
  const EvalSummary got = run_evaluation(o);
  REQUIRE(got.rows.size() == want.rows.size());
  for (std::size_t i = 0; i < got.rows.size(); ++i) {
    INFO(got.rows[i].uid);
    CHECK(got.rows[i].generated_tokens == want.rows[i].generated_tokens);
    CHECK(got.rows[i].metrics.cd == want.rows[i].metrics.cd);
  }
  for (const auto& e : fs::directory_iterator(dir.path("uninterrupted/meshes")))
    CHECK(slurp(e.path()) == slurp(o.out + "/meshes/" + e.path().filename().string()));
}
