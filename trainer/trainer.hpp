// `meshlm train`: one training run, torch-free interface for the CLI.
#pragma once

#include <string>
#include <vector>

#include "core/probe_request.hpp"

namespace meshlm {

struct TrainRunOptions {
  std::string config;    // run config (configs/train/*.yaml); with resume it may be empty: RUN/config.yaml
  std::string run_dir;   // where the run lives; created
  bool resume = false;   // continue the run in run_dir from its newest checkpoint
  std::vector<std::string> overrides;
  bool quiet = false;
  long stop_after = 0;   // stop (with a checkpoint) after this many steps of this invocation; 0: run to the end
  // With resume: let `config` replace the settings in RUN/config.yaml (else
  // a config that differs from them is refused, naming the settings).
  bool override_config = false;
};

struct TrainSummary {
  long steps = 0;
  double last_loss = 0;
  double best_val_loss = -1;
  std::string run_dir, last_checkpoint;
  bool interrupted = false;
};

// Throws Error (before any step) for a bad config, a missing dataset, an
// unwritable run folder, an existing run without --resume, or a corrupt
// checkpoint; stops with an Error at a non-finite loss, keeping the last
// good checkpoint. SIGINT / SIGTERM: finishes the step, checkpoints, returns.
// `probe` runs train.probe.* after its checkpoints (rank 0; the other ranks
// wait in the next collective, so distributed.timeout_s must cover it). The
// CLI passes eval's; a run with train.probe.data and no probe is refused.
TrainSummary run_training(const TrainRunOptions& options, const ProbeHook& probe = {});

// train.local_ranks of the config this invocation would run (a resume's
// own config.yaml, the overrides on top): above 1, the CLI starts that many
// processes of itself, each calling run_training as one rank.
int local_ranks_of(const TrainRunOptions& options);

}  // namespace meshlm
