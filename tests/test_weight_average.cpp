// train.ema_decay: the checkpoint's model.safetensors is the float64
// recurrence over the live weights of every step, training itself is
// unchanged, validation scores the average, and resume stays bit for bit.
#include <catch2/catch.hpp>

#include <filesystem>

#include "model/model_file.hpp"
#include "model/teacher_forcing.hpp"
#include "model/weights.hpp"
#include "tests/temp_dir.hpp"
#include "tests/tiny_run.hpp"
#include "trainer/metrics_log.hpp"
#include "trainer/train_config.hpp"
#include "trainer/trainer.hpp"
#include "trainer/weight_average.hpp"

using namespace meshlm;
using test::TempDir;
using test::losses;

namespace {

std::map<std::string, torch::Tensor> weights_of(const std::string& safetensors) {
  const MeshLM m = load_model(safetensors);
  std::map<std::string, torch::Tensor> out;
  for (const auto& [name, t] : module_tensors(*m)) out[name] = t.detach().to(torch::kFloat64);
  return out;
}

double max_difference(const std::map<std::string, torch::Tensor>& a, const std::map<std::string, torch::Tensor>& b) {
  double worst = 0;
  for (const auto& [name, t] : a) worst = std::max(worst, (t - b.at(name)).abs().max().item<double>());
  return worst;
}

}  // namespace

TEST_CASE("weight average: model.safetensors is the float64 recurrence over every step's live weights", "[trainer][ema]") {
  TempDir dir;
  test::prepare_data(dir);
  const std::string config = test::write_config(dir);
  const std::vector<std::string> overrides{"train.ema_decay=0.9", "train.steps=4", "train.checkpoint_every=1", "train.keep_last=10"};
  run_training({config, dir.path("run"), false, overrides, true, 0});

  // The weights before the first step, as the trainer makes them.
  const RunConfig c = RunConfig::from_file(config, overrides);
  torch::manual_seed(c.train.seed);
  MeshLM initial(c.model);
  std::map<std::string, torch::Tensor> average;
  for (const auto& [name, t] : module_tensors(*initial)) average[name] = t.detach().to(torch::kFloat64);
  std::map<std::string, torch::Tensor> live;
  for (long step = 1; step <= 4; ++step) {
    live = weights_of(dir.path("run/checkpoints/step_" + std::to_string(step) + "/training.safetensors"));
    const double d = WeightAverage::decay_at(0.9, step);
    for (auto& [name, a] : average) a = d * a + (1 - d) * live.at(name);
  }
  CHECK(WeightAverage::decay_at(0.9, 1) == Approx(2.0 / 11.0));
  CHECK(WeightAverage::decay_at(0.9, 1000) == 0.9);
  const auto saved = weights_of(dir.path("run/checkpoints/step_4/model.safetensors"));
  REQUIRE(saved.size() == average.size());
  const double gap = max_difference(saved, live);
  INFO("average against the live weights: " << gap);
  CHECK(gap > 1e-3);  // the average is not the live weights
  CHECK(max_difference(saved, average) < 1e-6);
}

TEST_CASE("weight average: training's losses are unchanged, validation scores the average, resume is bit for bit",
          "[trainer][ema][resume]") {
  TempDir dir;
  test::prepare_data(dir);
  const std::string config = test::write_config(dir);
  const std::vector<std::string> with{"train.ema_decay=0.8", "train.steps=10"};
  run_training({config, dir.path("plain"), false, {"train.steps=10"}, true, 0});
  run_training({config, dir.path("ema"), false, with, true, 0});
  TrainRunOptions stopped{config, dir.path("resumed"), false, with, true, 7};
  run_training(stopped);
  stopped.resume = true;
  stopped.stop_after = 0;
  run_training(stopped);

  const auto plain = losses(dir.path("plain")), ema = losses(dir.path("ema")), resumed = losses(dir.path("resumed"));
  REQUIRE(plain.size() == 10);
  REQUIRE(ema == plain);  // the average never feeds back into training
  REQUIRE(resumed == ema);
  for (const char* file : {"model.safetensors", "training.safetensors"}) {
    INFO(file);
    const std::string a = test::slurp(dir.path("ema/checkpoints/step_10/") + file);
    CHECK(!a.empty());
    CHECK(a == test::slurp(dir.path("resumed/checkpoints/step_10/") + file));
  }

  // The last validation (step 10) is the teacher-forced loss of the average.
  const std::vector<MetricsLine> lines = read_metrics(dir.path("ema/metrics.jsonl"));
  REQUIRE(lines.back().has_val);
  const RunConfig c = RunConfig::from_file(config, with);
  torch::set_num_threads(c.train.threads);
  MeshLM average = load_model(dir.path("ema/checkpoints/step_10/model.safetensors"));
  MeshLM live = load_model(dir.path("ema/checkpoints/step_10/training.safetensors"));
  const double of_average = teacher_forced_loss(average, c.train.eval_data, c.loader, c.train.eval_batches, c.train.points, false).mean_loss;
  const double of_live = teacher_forced_loss(live, c.train.eval_data, c.loader, c.train.eval_batches, c.train.points, false).mean_loss;
  CHECK(lines.back().val_loss == Approx(of_average).epsilon(1e-6));
  CHECK(std::abs(of_live - of_average) > 1e-4);
  // Without an average the checkpoint has no second weights file.
  CHECK_FALSE(std::filesystem::exists(dir.path("plain/checkpoints/step_10/training.safetensors")));
}
