// The settings of a training run: `train:` and `loader:` sections of a run
// config, next to its `model:` section (usually through `defaults:`).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>

#include "core/config_reader.hpp"
#include "core/settings_table.hpp"
#include "core/cpu_features.hpp"
#include "data/loader.hpp"
#include "model/model_config.hpp"

namespace meshlm {

struct TrainConfig {
  std::string train_data, eval_data;  // prepared .h5 files
  long steps = 1000;
  // Token budget: stop after the step at which the predicted training tokens
  // reach it (0: off). `steps` stays the upper bound; the schedule runs on
  // whichever budget is further spent, so that it ends where training ends.
  long max_tokens = 0;
  int batch_size = 1;   // per micro-step: per process under meshlm launch, shared by the local_ranks processes
  // Data-parallel processes this training starts on its own machine, a
  // thread each, splitting batch_size between them (train launches itself):
  // on 2 cores two one-thread processes ran 1.19x-1.39x the tokens/s of one
  // two-thread process (bench/results-launch-vs-one.txt), before the model
  // library's own loops ran on every thread; since, the tiny model's are
  // level and opt-125m's one process 1.27x faster (docs/benchmarks.md). A number, or
  // "auto": `meshlm train` picks one when the run starts (auto_local_ranks)
  // and writes it into config.yaml, so that a resume keeps the same ranks.
  std::string local_ranks = "auto";
  // The processes as a number; "auto" is 1 where nothing resolved it (a
  // training started in-process, or under meshlm launch).
  int local_rank_count() const;
  // Packed training: a micro-batch's samples end to end in one row (prefix
  // and tokens per sample, attention inside each), no padding. With
  // tokens_per_batch > 0 a micro-batch is as many samples as fit that many
  // positions (one process only), else batch_size samples.
  bool pack = false;
  long tokens_per_batch = 0;
  bool packed() const { return pack || tokens_per_batch > 0; }
  int grad_accum = 1;
  int points = kDefaultEncoderPoints;  // of each sample's cloud fed to the encoder
  double lr = 1e-4, warmup_start_lr = 1e-6, min_lr = 6e-5;
  long warmup_steps = 100;
  double weight_decay = 0.1;
  std::array<double, 2> betas{0.9, 0.999};
  double grad_clip = 1.0;
  // An exponential moving average of the weights, evaluated and saved for
  // evaluation (trainer/weight_average.hpp); 0: off.
  double ema_decay = 0;
  long eval_every = 100, eval_batches = 8;
  long log_every = 10;
  long checkpoint_every = 100;
  int keep_last = 3;
  std::uint64_t seed = 0;
  int threads = 0;      // 0: all cores
  // "float32", or "bfloat16": autocast, bf16 matrix products with float32
  // weights, gradients and optimizer state.
  std::string precision = "auto";
  // float32 linears under autograd multiply by weights packed once per
  // optimizer step where oneDNN's brgemm runs (model/step_packed_linear.hpp);
  // false: ATen's BLAS, which packs at every product.
  bool packed_weights = true;
  // "mesh": next-token loss on mesh tokens; "occupancy": encoder pretraining
  // (model/occupancy.hpp), the decoder unused, the encoder alone optimized.
  std::string objective = "mesh";
  bool occupancy() const { return objective == "occupancy"; }
  double occupancy_near_weight = 0.1, occupancy_kl_weight = 1e-3;  // train.occupancy.{near_weight, kl_weight}
  int occupancy_queries = 0;  // train.occupancy.queries: per sample and step (0: all stored)
  // train.occupancy.sample_posterior: decode posterior samples while training
  // (Michelangelo) or its mean (meshlm's default), which scoring and the mesh
  // decoder read: measured on 8 corpus shapes, 600 steps, samples left the
  // mean's IoU at 0.50 while the mean reached 0.91 (docs/results/pretraining.md).
  bool occupancy_sample_posterior = false;
  // train.probe.*: after a checkpoint, generate from the first `shapes` of a
  // held-out dataset and record their CD against training hours
  // (RUN/probe.jsonl, RUN/probe.svg), every `every` steps (0: at every
  // checkpoint) and after the last step. Greedy by default; `greedy: false`
  // samples as eval does (top-k 50, top-p 0.95, seed 0), which the
  // generalization study found does not loop where greedy decoding does.
  // `seen_data` probes the first `shapes` of a second set the same way, the
  // run's own training shapes ("train": train_data), so the curves show when
  // the decoder fits what it was shown and whether unseen shapes follow
  // (RUN/probe-seen.jsonl, drawn into RUN/probe.svg beside the held-out curve).
  std::string probe_data, probe_seen_data;
  // train.init: start from every weight of this model (run folder,
  // checkpoint or model file; model/model_file.hpp) with a fresh optimizer
  // and schedule: a fine-tuning. After model.encoder.init; a resume ignores both.
  std::string init;
  long probe_shapes = 16, probe_every = 0;
  int probe_samples = 2048;
  bool probe_greedy = true;
  // precision resolved on this CPU (auto: bfloat16 only with bfloat16 units; core/cpu_features.hpp).
  std::string precision_used() const { return resolve_precision(precision, "train.precision"); }
  bool bfloat16() const { return precision_used() == "bfloat16"; }
  bool budget_spent(long step, long tokens) const { return step >= steps || (max_tokens > 0 && tokens >= max_tokens); }

  // Every setting of the `train:` mapping, once (core/settings_table.hpp).
  template <typename Config, typename F>
  static void for_each_setting(Config& c, F&& f) {
    f("", "train_data", c.train_data, "prepared .h5 to train on");
    f("", "eval_data", c.eval_data, "prepared .h5 for val_loss (and eval's default split)");
    f("", "steps", c.steps, "optimizer steps (the upper bound when max_tokens is set)");
    f("", "max_tokens", c.max_tokens, "stop once this many training tokens are seen (0: steps alone)");
    f("", "batch_size", c.batch_size, "samples per micro-step (under meshlm launch: per process)");
    f("", "local_ranks", c.local_ranks, "processes on this machine, a thread each, sharing batch_size (auto: as many as its threads)");
    f("", "pack", c.pack, "a micro-batch's samples end to end in one row, no padding");
    f("", "tokens_per_batch", c.tokens_per_batch, "packed: as many samples as fit this many positions (0: batch_size)");
    f("", "grad_accum", c.grad_accum, "micro-steps per optimizer step");
    f("", "points", c.points, "points of each cloud fed to the encoder");
    f("", "lr", c.lr, "peak learning rate, after warmup");
    f("", "warmup_start_lr", c.warmup_start_lr, "learning rate at step 0");
    f("", "min_lr", c.min_lr, "learning rate at the end of the cosine decay");
    f("", "warmup_steps", c.warmup_steps, "linear warmup steps");
    f("", "weight_decay", c.weight_decay, "AdamW weight decay");
    f("", "betas", c.betas, "AdamW betas");
    f("", "grad_clip", c.grad_clip, "gradient norm clip (0: off)");
    f("", "ema_decay", c.ema_decay, "weight average kept for evaluation (0: off)");
    f("", "eval_every", c.eval_every, "steps between val_loss measurements");
    f("", "eval_batches", c.eval_batches, "batches of eval_data per val_loss");
    f("", "log_every", c.log_every, "steps between metrics.jsonl lines");
    f("", "checkpoint_every", c.checkpoint_every, "steps between checkpoints");
    f("", "keep_last", c.keep_last, "checkpoints kept");
    f("", "seed", c.seed, "seed of weights, data order and augmentation");
    f("", "threads", c.threads, "intra-op threads (0: all cores)");
    f("", "precision", c.precision, "auto (bfloat16 where the CPU has bfloat16 units), float32 or bfloat16");
    f("", "packed_weights", c.packed_weights, "float32: weights packed once per step where oneDNN's brgemm runs (AVX-512, AMX)");
    f("", "objective", c.objective, "mesh (next-token loss) or occupancy (encoder pretraining)");
    f("", "init", c.init, "start from every weight of this run folder, checkpoint or model file");
    f("occupancy", "near_weight", c.occupancy_near_weight, "weight of the near-surface queries' loss");
    f("occupancy", "kl_weight", c.occupancy_kl_weight, "weight of the latents' KL term");
    f("occupancy", "queries", c.occupancy_queries, "stored queries per sample and step (0: all)");
    f("occupancy", "sample_posterior", c.occupancy_sample_posterior, "decode posterior samples instead of the mean");
    f("probe", "data", c.probe_data, "held-out .h5 whose first shapes are generated after checkpoints");
    f("probe", "shapes", c.probe_shapes, "shapes per probe");
    f("probe", "every", c.probe_every, "steps between probes (0: every checkpoint)");
    f("probe", "samples", c.probe_samples, "surface samples per shape for the probe's CD");
    f("probe", "greedy", c.probe_greedy, "greedy decoding (false: eval's sampling)");
    f("probe", "seen_data", c.probe_seen_data, "a second probe set from the training split (train: train_data)");
  }

  static TrainConfig read(ConfigReader section);
  void validate() const;
};

// Everything one run reads, from one file plus key=value overrides.
struct RunConfig {
  ModelConfig model;
  TrainConfig train;
  LoaderConfig loader;
  // distributed.timeout_s: how long a rank waits in a collective for the
  // others before it gives up naming them. Rank 0 validates and writes
  // checkpoints while the others wait in the next collective, so it must
  // exceed the longest of those.
  int distributed_timeout_s = 300;
  std::string source;  // the file it came from
  std::string resolved_yaml;
  // "file:line: train.points" of the values checked against the data once
  // it is open (check_against_data in the trainer), by key path.
  std::map<std::string, std::string> where;

  // The `distributed:` mapping's settings (core/settings_table.hpp).
  template <typename Config, typename F>
  static void for_each_distributed_setting(Config& c, F&& f) {
    f("", "timeout_s", c.distributed_timeout_s, "seconds a rank waits in a collective before naming the missing ranks");
  }

  static RunConfig from_file(const std::string& path, const std::vector<std::string>& overrides);
  // As from_file, from a reader (finished here): r.asked() then lists the
  // keys read.
  static RunConfig read(ConfigReader& r);
};

// train.local_ranks "auto" on a machine of `cores` cores: the largest count
// up to the run's threads (train.threads, 0: `cores`) that divides
// batch_size and leaves each rank at least one of the training split's
// `samples`; 1 for a token budget (tokens_per_batch), for encoder
// pretraining, which one process runs, and for a decoder of at least
// kOneProcessDecoderWeights weights: every rank all-reduces every gradient
// and runs the whole AdamW step, work that grows with the weights.
int auto_local_ranks(const TrainConfig& train, const DecoderConfig& decoder, int cores, long samples);

// Measured on 2 cores (2026-12-24, AMD EPYC, bench/bench_step_ratio.sh on
// the generalization recipe): the tiny decoder (3.1M weights) trained
// 0.93-1.03x as fast as one process as two ranks, opt-125m's (85M) 1.27x
// faster in float32 and bfloat16. The line is drawn between them.
constexpr long kOneProcessDecoderWeights = 16'000'000;

// The decoder's weight matrices (attention and FFN; no embeddings, norms or biases).
long decoder_weights(const DecoderConfig& decoder);

// Every setting a run config can hold, with its default and doc line, in the
// order RUN/config.yaml writes them (train --help lists them).
std::vector<SettingRow> run_config_settings();

// The settings two resolved configs disagree on, as "key.path: a -> b"
// (a key only one has: "(none)" on the other side), in key order.
std::vector<std::string> differing_settings(const std::string& yaml_a, const std::string& yaml_b);

}  // namespace meshlm
