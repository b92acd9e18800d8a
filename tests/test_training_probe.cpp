// train.probe.*: a run scores its generations on held-out shapes after its
// checkpoints, against training hours that carry over a resume.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/checkpoint_folder.hpp"
#include "core/error.hpp"
#include "data/dataset.hpp"
#include "eval/evaluator.hpp"
#include "eval/run_probe.hpp"
#include "tests/temp_dir.hpp"
#include "tests/tiny_run.hpp"
#include "trainer/trainer.hpp"

using namespace meshlm;
namespace fs = std::filesystem;

namespace {

// Per generation of an eval's samples.csv: its length, how it ended and the
// mesh it decoded to (what a decoding decides; not the timing).
std::string generation_columns(const std::string& samples_csv) {
  std::ifstream in(samples_csv);
  std::string line, out;
  std::getline(in, line);
  std::vector<std::string> names;
  for (std::stringstream header(line); std::getline(header, line, ',');) names.push_back(line);
  const std::vector<std::string> wanted = {"generated_tokens", "status", "num_v", "num_f", "cd"};
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    for (std::stringstream row(line); std::getline(row, line, ',');) cells.push_back(line);
    for (std::size_t k = 0; k < names.size() && k < cells.size(); ++k)
      if (std::find(wanted.begin(), wanted.end(), names[k]) != wanted.end()) out += names[k] + "=" + cells[k] + " ";
    out += "\n";
  }
  return out;
}

// What the tests' probes run (train.probe.shapes=2, samples=256, on the
// training split), as an eval of `checkpoint` into `out`.
EvalOptions eval_as_probe(const test::TempDir& dir, const std::string& checkpoint, const std::string& out, bool greedy) {
  EvalOptions e;
  e.checkpoint = dir.path(checkpoint);
  e.data = dir.path("data/train.h5");
  e.out = dir.path(out);
  e.limit = 2;
  e.samples = 256;
  e.condition_samples = 256;
  e.perplexity_batches = 1;
  e.threads = 1;
  e.progress = false;
  e.sampling.greedy = greedy;
  return e;
}

}  // namespace

TEST_CASE("train.probe: held-out CD at each probe against training hours, kept over a resume", "[trainer][probe]") {
  test::TempDir dir;
  test::prepare_data(dir);
  const std::string config = test::write_config(dir);
  // The training split as probe data: it has more than 2 shapes (eval.h5 has 1).
  const std::vector<std::string> overrides = {"train.steps=10", "train.probe.data=" + dir.path("data/train.h5"),
                                              "train.probe.shapes=2", "train.probe.every=5", "train.probe.samples=256"};
  TrainRunOptions o{config, dir.path("run"), false, overrides, true, 5};
  CHECK(run_training(o, run_probe).interrupted);
  REQUIRE(read_probe_lines(dir.path("run/probe.jsonl")).size() == 1);
  // The first part's training time as the checkpoint keeps it, made 1000 s
  // (manifest rewritten) so that hours that restarted at the resume could
  // not pass for carried-over ones.
  const std::string step5 = dir.path("run/checkpoints/step_5");
  nlohmann::json state = nlohmann::json::parse(test::slurp(step5 + "/state.json"));
  const double first_seconds = state["train_seconds"].get<double>();
  CHECK(read_probe_lines(dir.path("run/probe.jsonl"))[0].hours == Approx(first_seconds / 3600).epsilon(1e-12));
  state["train_seconds"] = 1000.0;
  { std::ofstream(step5 + "/state.json") << state.dump(2) << "\n"; }
  write_manifest(step5, {"model.safetensors", "optimizer.pt", "rng.pt", "state.json"});
  o.resume = true;
  o.stop_after = 0;
  const auto t0 = std::chrono::steady_clock::now();
  run_training(o, run_probe);
  const double resumed_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const std::vector<ProbeLine> lines = read_probe_lines(dir.path("run/probe.jsonl"));
  REQUIRE(lines.size() == 2);
  CHECK(lines[0].step == 5);
  CHECK(lines[1].step == 10);
  CHECK(lines[0].hours > 0);
  // The resumed run's hours start where the checkpoint's stopped.
  CHECK(lines[1].hours * 3600 > 1000);
  CHECK(lines[1].hours * 3600 < 1000 + resumed_wall);
  const nlohmann::json state10 = nlohmann::json::parse(test::slurp(dir.path("run/checkpoints/step_10/state.json")));
  CHECK(lines[1].hours == Approx(state10["train_seconds"].get<double>() / 3600).epsilon(1e-12));
  for (const ProbeLine& l : lines) {
    CHECK(l.samples == 2);
    CHECK(l.floor_cd > 0);
    CHECK((l.decoded == 0 || std::isfinite(l.cd)));
  }
  CHECK(fs::exists(dir.path("run/probe.svg")));
  CHECK(fs::exists(dir.path("run/probe/step_10/summary.json")));

  // The probe is an evaluation of the checkpoint: eval with the same options
  // gives the same CD.
  const EvalSummary s = run_evaluation(eval_as_probe(dir, "run/checkpoints/step_10", "eval10", true));
  CHECK(s.samples == 2);
  REQUIRE(lines[1].decoded > 0);  // else the CDs below would both be NaN, and equal by nothing
  CHECK(s.decoded == lines[1].decoded);
  CHECK(s.cd == lines[1].cd);

  // A trainer started without a probe refuses a config that asks for one,
  // before it writes anything.
  TrainRunOptions bare{config, dir.path("bare"), false, overrides, true, 0};
  CHECK_THROWS_WITH(run_training(bare), Catch::Contains("train.probe.data"));
  CHECK_FALSE(fs::exists(dir.path("bare")));
  CHECK_THROWS_WITH(run_training({config, dir.path("bad"), false, {"train.probe.shapes=0"}, true, 0}),
                    Catch::Contains("train.probe.shapes"));
}

TEST_CASE("train.probe.greedy false: the probe samples as eval does with the same seed", "[trainer][probe]") {
  test::TempDir dir;
  test::prepare_data(dir);
  const std::string config = test::write_config(dir);
  const std::vector<std::string> overrides = {"train.steps=5", "train.probe.data=" + dir.path("data/train.h5"),
                                              "train.probe.shapes=2", "train.probe.samples=256",
                                              "train.probe.greedy=false"};
  run_training({config, dir.path("run"), false, overrides, true, 0}, run_probe);
  REQUIRE(read_probe_lines(dir.path("run/probe.jsonl")).size() == 1);

  auto eval_tokens = [&](bool greedy, const std::string& out) {
    run_evaluation(eval_as_probe(dir, "run/checkpoints/step_5", out, greedy));
    return generation_columns(dir.path(out + "/samples.csv"));
  };
  const std::string probed = generation_columns(dir.path("run/probe/step_5/samples.csv"));
  INFO(probed);
  CHECK(probed == eval_tokens(false, "sampled"));
  CHECK(probed != eval_tokens(true, "greedy"));
}

TEST_CASE("train.probe.seen_data: the training shapes probed beside the held-out ones, on one plot", "[trainer][probe]") {
  test::TempDir dir;
  test::prepare_data(dir);
  const std::string config = test::write_config(dir);
  // eval.h5 holds the held-out shapes, "train" the run's own training split.
  const std::vector<std::string> overrides = {"train.steps=4", "train.probe.data=" + dir.path("data/eval.h5"),
                                              "train.probe.seen_data=train", "train.probe.shapes=2",
                                              "train.probe.every=2", "train.probe.samples=256"};
  run_training({config, dir.path("run"), false, overrides, true, 0}, run_probe);
  const std::vector<ProbeLine> unseen = read_probe_lines(dir.path("run/probe.jsonl"));
  const std::vector<ProbeLine> seen = read_probe_lines(dir.path("run/probe-seen.jsonl"));
  REQUIRE(unseen.size() == 2);
  REQUIRE(seen.size() == 2);
  CHECK(seen[0].step == unseen[0].step);
  CHECK(seen[1].step == 4);
  CHECK(seen[1].hours == unseen[1].hours);  // one checkpoint, probed twice
  // The seen probe generated from the training split's first shapes.
  const std::string csv = test::slurp(dir.path("run/probe-seen/step_4/samples.csv"));
  const DatasetReader train(dir.path("data/train.h5"));
  CHECK_THAT(csv, Catch::Contains("\n" + train.read(0).uid + ","));
  CHECK_THAT(test::slurp(dir.path("run/probe/step_4/samples.csv")),
             Catch::Contains("\n" + DatasetReader(dir.path("data/eval.h5")).read(0).uid + ","));
  const std::string svg = test::slurp(dir.path("run/probe.svg"));
  CHECK_THAT(svg, Catch::Contains(">seen<") && Catch::Contains(">unseen<"));
  // config.yaml keeps the resolved path, so a resume probes the same shapes.
  CHECK_THAT(test::slurp(dir.path("run/config.yaml")), Catch::Contains("seen_data: " + dir.path("data/train.h5")));
  // Without a held-out probe there is no curve to draw beside: refused by name.
  CHECK_THROWS_WITH(run_training({config, dir.path("run2"), false, {"train.probe.seen_data=train"}, true, 0}, run_probe),
                    Catch::Contains("train.probe.seen_data needs train.probe.data"));
}
