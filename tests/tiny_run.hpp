// A tiny prepared dataset and run config that the trainer, eval and sweep
// tests share: eight squashed icospheres, a two-layer model.
#pragma once

#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "data/prepare/prepare.hpp"
#include "tests/sphere_assets.hpp"
#include "trainer/metrics_log.hpp"
#include "trainer/trainer.hpp"

namespace meshlm::test {

// `count` distinct squashed spheres, prepared into train/eval; occupancy
// samples (on a coarse grid) only for the pretraining tests that need them.
inline void prepare_data(const TempDir& dir, int count = 8, bool occupancy = false) {
  PrepareConfig c;
  c.inputs = {write_squashed_spheres(dir, count, 0.4, 0.07)};
  c.output = dir.path("data");
  c.sdf_enabled = false;
  c.points_source = "mesh";
  c.points = 128;
  c.occupancy_enabled = occupancy;
  c.sdf_resolution = 32;
  c.occupancy.uniform = 256;
  c.occupancy.near = 256;
  c.eval_size = 2;
  c.progress = false;
  run_prepare(c);
}

inline std::string write_config(const TempDir& dir) {
  return dir.file("run.yaml",
                  "model:\n  tokenizer: amt\n  max_faces: 100\n"
                  "  decoder: {layers: 2, hidden: 32, heads: 2, ffn: 64, pre_layer_norm: true, dropout: 0.1}\n"
                  "  encoder: {width: 32, heads: 2, num_latents: 8, encoder_layers: 1, decoder_layers: 1, embed_dim: 8, trainable: true}\n"
                  "train:\n  train_data: " + dir.path("data/train.h5") + "\n  eval_data: " + dir.path("data/eval.h5") +
                      "\n  steps: 20\n  batch_size: 2\n  points: 128\n  lr: 3.0e-3\n  warmup_steps: 3\n  min_lr: 1.0e-4\n"
                      "  eval_every: 10\n  eval_batches: 1\n  log_every: 5\n  checkpoint_every: 5\n  keep_last: 2\n  threads: 1\n"
                      // float32 on every CPU: the golden curve and the references are float32's
                      "  precision: float32\n");
}

// The logged loss of every step of a run.
inline std::vector<double> losses(const std::string& run) {
  std::vector<double> out;
  for (const auto& m : read_metrics(run + "/metrics.jsonl")) out.push_back(m.loss);
  return out;
}

// Two runs' loss curves: `steps` long each, step by step within `epsilon`
// (relative).
inline void check_curves_match(const std::vector<double>& got, const std::vector<double>& want, std::size_t steps,
                               double epsilon) {
  REQUIRE(got.size() == steps);
  REQUIRE(want.size() == steps);
  for (std::size_t i = 0; i < steps; ++i) {
    INFO("step " << i + 1);
    CHECK(std::isfinite(got[i]));
    CHECK(got[i] == Approx(want[i]).epsilon(epsilon));
  }
}

// The tiny data and config in `dir`, and a run of `steps` steps in dir/run:
// a model that decodes something, for the tests of what uses one.
inline std::string trained_tiny_run(const TempDir& dir, int steps = 4) {
  prepare_data(dir);
  const std::string config = write_config(dir);
  run_training({config, dir.path("run"), false, {"train.steps=" + std::to_string(steps)}, true, 0});
  return config;
}

}  // namespace meshlm::test
