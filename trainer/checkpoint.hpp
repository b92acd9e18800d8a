// Checkpoints: RUN/checkpoints/step_<N>/ with model.safetensors (config in
// its metadata), optimizer.pt, rng.pt, state.json and manifest.json (size
// and FNV-1a hash of every file, written last). With a weight average,
// model.safetensors holds the average (what evaluation reads) and
// training.safetensors the live weights (what training resumes from).
// Written under a temporary name and renamed, so a crash leaves the previous
// checkpoint intact; a checkpoint whose files do not match its manifest is
// refused.
#pragma once

#include <torch/torch.h>

#include <string>

#include "core/checkpoint_folder.hpp"  // latest_checkpoint
#include "model/mesh_lm.hpp"
#include "trainer/weight_average.hpp"

namespace meshlm {

// state.json's "format": raised whenever its fields change meaning, so that a
// checkpoint of another format is refused by name instead of misread.
constexpr int kCheckpointFormat = 1;

struct TrainState {
  long step = 0;
  int epoch = 0;
  long position_in_epoch = 0;  // samples of the epoch consumed, dropped ones included
  double best_val_loss = -1;
  long best_step = -1;
  long tokens = 0;  // predicted training tokens so far (train.max_tokens counts these)
  double train_seconds = 0;  // wall time in training steps and validation, over every resume
};

// `average`: the run's weight average, or null.
std::string save_checkpoint(const std::string& run_dir, MeshLMImpl& model, torch::optim::Optimizer& optimizer,
                            const TrainState& state, WeightAverage* average = nullptr);

// Verifies the manifest and the format, then restores weights, optimizer,
// RNG, state and the weight average. A checkpoint written without an
// average starts `average` at its weights; one written with an average
// resumes a run without one from its live weights.
TrainState load_checkpoint(const std::string& dir, MeshLMImpl& model, torch::optim::Optimizer& optimizer,
                           WeightAverage* average = nullptr);

// Keeps the newest `keep_last` checkpoints and the one of `best_step`.
void prune_checkpoints(const std::string& run_dir, int keep_last, long best_step);

}  // namespace meshlm
