// Training runs on a tiny model: the loss falls, a stopped-and-resumed run
// repeats the uninterrupted one bit for bit, bad input fails before step 1.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/checkpoint_folder.hpp"
#include "core/cpu_features.hpp"
#include "core/error.hpp"
#include "data/io/mesh_io.hpp"
#include "data/prepare/prepare.hpp"
#include "model/model_file.hpp"
#include "model/packed_linear.hpp"
#include "model/step_packed_linear.hpp"
#include "model/weights.hpp"
#include "tests/temp_dir.hpp"
#include "tests/tiny_run.hpp"
#include "trainer/metrics_log.hpp"
#include "trainer/trainer.hpp"

using namespace meshlm;
using test::TempDir;
using test::losses;
using test::prepare_data;
using test::write_config;

TEST_CASE("training resumes bit for bit and the loss falls", "[trainer][resume]") {
  TempDir dir;
  prepare_data(dir);
  const std::string config = write_config(dir);
  TrainRunOptions a{config, dir.path("a"), false, {}, true, 0};
  run_training(a);
  TrainRunOptions b{config, dir.path("b"), false, {}, true, 10};
  const TrainSummary first = run_training(b);
  CHECK(first.interrupted);
  b.resume = true;
  b.stop_after = 0;
  run_training(b);
  const auto la = losses(dir.path("a")), lb = losses(dir.path("b"));
  REQUIRE(la.size() == 20);
  REQUIRE(lb.size() == 20);
  for (int i = 0; i < 20; ++i) {
    INFO("step " << i + 1);
    CHECK(la[i] == lb[i]);  // exactly equal, not approximately
  }
  CHECK(la.back() < la.front());
  CHECK(std::filesystem::exists(dir.path("a/loss.svg")));
  CHECK(std::filesystem::exists(dir.path("a/config.yaml")));
  // keep_last 2 (+ the best): no more than three checkpoints remain.
  int kept = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path("a/checkpoints"))) kept += e.is_directory();
  CHECK(kept <= 3);
}

// A token budget (the equal-compute comparison of tokenizations): the run ends
// after the first step whose cumulative tokens reach it, and a stopped and
// resumed budgeted run repeats the uninterrupted one exactly.
TEST_CASE("train.max_tokens stops at the step that spends the budget and resumes exactly", "[trainer][max-tokens]") {
  TempDir dir;
  prepare_data(dir);
  const std::string config = write_config(dir);
  run_training({config, dir.path("free"), false, {"train.steps=12"}, true, 0});
  const auto free_lines = read_metrics(dir.path("free/metrics.jsonl"));
  REQUIRE(free_lines.size() == 12);
  for (std::size_t i = 1; i < free_lines.size(); ++i) CHECK(free_lines[i].train_tokens > free_lines[i - 1].train_tokens);
  // One token short of what 7 steps predicted: the budget is reached at step 7.
  const long budget = free_lines[6].train_tokens - 1;
  REQUIRE(budget > free_lines[5].train_tokens);
  const std::vector<std::string> overrides = {"train.steps=12", "train.max_tokens=" + std::to_string(budget)};
  const TrainSummary whole = run_training({config, dir.path("budget"), false, overrides, true, 0});
  CHECK_FALSE(whole.interrupted);
  CHECK(whole.steps == 7);
  CHECK(checkpoint_step(latest_checkpoint(dir.path("budget"))) == 7);
  const auto budget_lines = read_metrics(dir.path("budget/metrics.jsonl"));
  REQUIRE(budget_lines.size() == 7);
  CHECK(budget_lines.back().train_tokens == free_lines[6].train_tokens);  // same data, same order
  CHECK(budget_lines.back().tokens_per_s > 0);  // the last step is a log step

  TrainRunOptions r{config, dir.path("resumed"), false, overrides, true, 3};
  CHECK(run_training(r).interrupted);
  r.resume = true;
  r.stop_after = 0;
  const TrainSummary rest = run_training(r);
  CHECK_FALSE(rest.interrupted);
  CHECK(rest.steps == 4);
  const auto lb = losses(dir.path("budget")), lr = losses(dir.path("resumed"));
  REQUIRE(lr.size() == lb.size());
  for (std::size_t i = 0; i < lb.size(); ++i) {
    INFO("step " << i + 1);
    CHECK(std::to_string(lr[i]) == std::to_string(lb[i]));
    CHECK(lr[i] == lb[i]);
  }
  CHECK_THROWS_WITH(run_training({config, dir.path("bad"), false, {"train.max_tokens=-1"}, true, 0}),
                    Catch::Contains("max_tokens"));
}

// The sweeps' slow loss curves are generalization, not a model that cannot
// learn: one mesh without augmentation is memorized.
TEST_CASE("training memorizes a single mesh without augmentation", "[trainer][overfit]") {
  TempDir dir;
  prepare_data(dir, 3);  // eval_size 2: one training mesh
  const std::string config = write_config(dir);
  TrainRunOptions o{config, dir.path("run"), false,
                    {"train.steps=300", "train.lr=1.0e-2", "train.eval_data=", "loader.augment.enabled=false",
                     "model.decoder.dropout=0.0", "train.checkpoint_every=300"},
                    true, 0};
  run_training(o);
  const auto l = losses(dir.path("run"));
  REQUIRE(l.size() == 300);
  INFO("first " << l.front() << ", last " << l.back());
  CHECK(l.front() > 3.0);
  CHECK(l.back() < 0.1);
}

// A change that alters training numerics (initialization, data order,
// augmentation, the loss, the optimizer, the schedule) moves this curve. If
// the change is meant, rewrite the golden file and say why in the commit:
//   MESHLM_UPDATE_GOLDEN=1 build/tests/meshlm_model_tests "[golden]"
TEST_CASE("a short tiny run follows the golden loss curve (tests/golden/loss_curve_tiny.txt)", "[trainer][golden]") {
  TempDir dir;
  prepare_data(dir);
  // Both float32 paths: weights packed once per step (where oneDNN's brgemm
  // runs; elsewhere both runs are ATen's) and ATen's BLAS.
  const std::string packed = GENERATE(as<std::string>(), "true", "false");
  INFO("train.packed_weights=" << packed);
  TrainRunOptions o{write_config(dir), dir.path("run"), false, {"train.packed_weights=" + packed}, true, 0};
  const long packings = StepPackedWeights::packings();
  run_training(o);
  // The packed path did run where it can (once per weight per step), and only when asked.
  CHECK((StepPackedWeights::packings() > packings) == (packed == "true" && packed_linear_available()));
  const auto got = losses(dir.path("run"));
  REQUIRE(got.size() == 20);
  const std::string golden = std::string(MESHLM_SOURCE_DIR) + "/tests/golden/loss_curve_tiny.txt";
  if (std::getenv("MESHLM_UPDATE_GOLDEN") && packed == "false") {
    std::ofstream out(golden);
    out.precision(9);
    out << "# step loss: tests/test_trainer.cpp's golden run (tiny_run.hpp: its data and config)\n";
    for (std::size_t i = 0; i < got.size(); ++i) out << i + 1 << ' ' << got[i] << '\n';
    WARN("wrote " << golden);
  }
  std::ifstream in(golden);
  REQUIRE(in.good());
  std::vector<double> want;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    long step;
    double loss;
    fields >> step >> loss;
    want.push_back(loss);
  }
  // Bitwise on one machine; the tolerance leaves room for other vector units
  // (the attention's row kernels differ between AVX-512 and AVX2).
  test::check_curves_match(got, want, 20, 1e-4);
}

TEST_CASE("training: bad input fails before the first step, nothing overwritten", "[trainer][bad-input]") {
  TempDir dir;
  prepare_data(dir);
  const std::string config = write_config(dir);
  CHECK_THROWS_WITH(run_training({config, dir.path("r"), false, {"train.stpes=3"}, true, 0}),
                    Catch::Contains("unknown key 'train.stpes'") && Catch::Contains("did you mean 'train.steps'"));
  CHECK_THROWS_WITH(run_training({config, dir.path("r"), false, {"train.train_data=/no/such.h5"}, true, 0}),
                    Catch::Contains("/no/such.h5"));
  CHECK_THROWS_WITH(run_training({config, dir.path("r"), false, {"train.batch_size=zero"}, true, 0}),
                    Catch::Contains("train.batch_size") && Catch::Contains("an integer"));
  // Values only the data shows absurd, each named with where it was set.
  CHECK_THROWS_WITH(run_training({config, dir.path("r"), false, {"train.batch_size=1000000000"}, true, 0}),
                    Catch::Contains("override train.batch_size=1000000000: train.batch_size") &&
                        Catch::Contains("samples of " + dir.path("data/train.h5")));
  CHECK_THROWS_WITH(run_training({config, dir.path("r"), false, {"train.points=100000"}, true, 0}),
                    Catch::Contains("train.points 100000 is more than the") && Catch::Contains("points per mesh"));
  CHECK_THROWS_WITH(run_training({config, dir.path("r"), false, {"train.tokens_per_batch=100000", "train.max_tokens=5000"}, true, 0}),
                    Catch::Contains("train.max_tokens 5000 is below one batch"));
  CHECK_THROWS_WITH(run_training({config, dir.path("r"), false, {"train.ema_decay=1"}, true, 0}),
                    Catch::Contains("train.ema_decay must be in [0, 1)"));
  CHECK_THROWS_WITH(run_training({config, dir.path("r"), false, {"loader.reference_corruption.drop_faces=1"}, true, 0}),
                    Catch::Contains("loader.reference_corruption.drop_faces must be in [0, 1)"));
  CHECK_THROWS_WITH(run_training({config, dir.path("r"), false, {"loader.reference_corruption.jitter=-0.1"}, true, 0}),
                    Catch::Contains("loader.reference_corruption: jitter"));
  CHECK_THROWS_WITH(run_training({config, dir.path("r"), false, {"loader.reference_corruption.max_scale=-0.1"}, true, 0}),
                    Catch::Contains("max_scale must not be negative"));
  CHECK_FALSE(std::filesystem::exists(dir.path("r")));  // nothing written by any of them
  run_training({config, dir.path("r"), false, {"train.steps=5"}, true, 0});
  const auto before = losses(dir.path("r"));
  CHECK_THROWS_WITH(run_training({config, dir.path("r"), false, {"train.steps=5"}, true, 0}), Catch::Contains("--resume"));
  CHECK(losses(dir.path("r")) == before);
  // A corrupt checkpoint is refused.
  {
    std::fstream f(dir.path("r/checkpoints/step_5/optimizer.pt"), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(10);
    f.put('\x7f');
  }
  CHECK_THROWS_WITH(run_training({config, dir.path("r"), true, {"train.steps=8"}, true, 0}), Catch::Contains("checksum"));
  dir.file("file", "x");
  CHECK_THROWS_WITH(run_training({config, dir.path("file/run"), false, {}, true, 0}), Catch::Contains("file/run"));
}

TEST_CASE("training with the fused attention follows the reference attention's loss curve", "[trainer][attention]") {
  TempDir dir;
  prepare_data(dir);
  const std::string config = write_config(dir);
  run_training({config, dir.path("fused"), false, {"train.steps=12"}, true, 0});
  run_training({config, dir.path("reference"), false, {"train.steps=12", "model.decoder.attention=reference"}, true, 0});
  // Same data, dropout masks and weights; only the summation order of the
  // attention differs, so the curves agree to float32 rounding.
  test::check_curves_match(losses(dir.path("fused")), losses(dir.path("reference")), 12, 1e-4);
}

TEST_CASE("training in bfloat16 autocast follows the float32 loss curve loosely", "[trainer][bf16]") {
  TempDir dir;
  prepare_data(dir);
  const std::string config = write_config(dir);
  run_training({config, dir.path("f32"), false, {"train.steps=12"}, true, 0});
  run_training({config, dir.path("bf16"), false, {"train.steps=12", "train.precision=bfloat16"}, true, 0});
  const auto bf16 = losses(dir.path("bf16"));
  // bf16 rounding of every product, compounded over steps.
  test::check_curves_match(bf16, losses(dir.path("f32")), 12, 0.05);
  CHECK(bf16.back() < bf16.front());
  CHECK_THROWS_WITH(run_training({config, dir.path("x"), false, {"train.precision=fp8"}, true, 0}),
                    Catch::Contains("train.precision must be auto, float32 or bfloat16, got 'fp8'"));
}

TEST_CASE("train.precision auto: bfloat16 only on a CPU with bfloat16 units, recorded in metrics and config.yaml",
          "[trainer][bf16]") {
  TempDir dir;
  prepare_data(dir);
  const std::string config = write_config(dir);
  run_training({config, dir.path("auto"), false, {"train.steps=5", "train.precision=auto"}, true, 0});
  const std::string expected = cpu_features().native_bf16() ? "bfloat16" : "float32";
  INFO("this CPU: " << cpu_features().model_name << " (" << cpu_features().flags() << ")");
  CHECK(resolve_precision("auto", "k") == expected);
  CHECK(resolve_precision("float32", "k") == "float32");
  CHECK(resolve_precision("bfloat16", "k") == "bfloat16");
  CHECK(bfloat16_warning("k").empty() == cpu_features().native_bf16());
  // The log step (log_every 5) records what its throughput was measured in.
  const std::vector<MetricsLine> lines = read_metrics(dir.path("auto/metrics.jsonl"));
  REQUIRE(lines.size() == 5);
  CHECK(lines[4].precision == expected);
  CHECK(lines[3].precision.empty());  // not a log step: no throughput, no precision
  // config.yaml keeps "auto", so a resume on another CPU chooses again, and says what it chose here.
  CHECK_THAT(test::slurp(dir.path("auto/config.yaml")), Catch::Contains("precision: auto  # " + expected + " on "));
  // The same curve as naming the choice explicitly.
  run_training({config, dir.path("named"), false, {"train.steps=5", "train.precision=" + expected}, true, 0});
  CHECK(losses(dir.path("auto")) == losses(dir.path("named")));
}

TEST_CASE("train.init: a run starts from another run's weights with a fresh optimizer, another tokenizer is refused",
          "[trainer][init]") {
  TempDir dir;
  prepare_data(dir);
  const std::string config = write_config(dir);
  run_training({config, dir.path("a"), false, {"train.steps=4"}, true, 0});
  // lr ~0: one step leaves the weights where train.init put them.
  run_training({config, dir.path("b"), false,
                {"train.steps=1", "train.init=" + dir.path("a"), "train.lr=1e-12", "train.min_lr=0", "train.warmup_start_lr=0",
                 "train.warmup_steps=0", "train.weight_decay=0"},
                true, 0});
  const MeshLM a = load_model(resolve_model_file(dir.path("a")));
  const MeshLM b = load_model(resolve_model_file(dir.path("b")));
  const auto ta = module_tensors(*a), tb = module_tensors(*b);
  REQUIRE(ta.size() == tb.size());
  double largest = 0;
  for (const auto& [name, t] : ta) largest = std::max(largest, (t - tb.at(name)).abs().max().item<double>());
  CHECK(largest < 1e-6);
  // A fresh run differs from a by far more.
  run_training({config, dir.path("fresh"), false, {"train.steps=1", "train.lr=1e-12", "train.min_lr=0",
                                                   "train.warmup_start_lr=0", "train.warmup_steps=0"}, true, 0});
  const auto tf = module_tensors(*load_model(resolve_model_file(dir.path("fresh"))));
  double apart = 0;
  for (const auto& [name, t] : ta) apart = std::max(apart, (t - tf.at(name)).abs().max().item<double>());
  CHECK(apart > 1e-4);
  CHECK_THROWS_WITH(run_training({config, dir.path("c"), false, {"train.init=" + dir.path("a"), "model.tokenizer=naive",
                                                                  "model.max_seq_ratio=1.0", "loader.max_seq_ratio=1.01"},
                                  true, 0}),
                    Catch::Contains("train.init:") && Catch::Contains("tokenizer amt"));
  CHECK_FALSE(std::filesystem::exists(dir.path("c/config.yaml")));
}
