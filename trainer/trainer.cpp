#include "trainer/trainer.hpp"

#include <torch/torch.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <thread>

#include "core/atomic_file.hpp"
#include "core/cpu_features.hpp"
#include "core/error.hpp"
#include "core/machine_share.hpp"
#include "data/dataset.hpp"
#include "data/loader.hpp"
#include "model/autocast.hpp"
#include "model/mesh_lm.hpp"
#include "model/model_file.hpp"
#include "model/occupancy.hpp"
#include "model/step_packed_linear.hpp"
#include "model/teacher_forcing.hpp"
#include "trainer/checkpoint.hpp"
#include "trainer/distributed.hpp"
#include "trainer/metrics_log.hpp"
#include "trainer/schedule.hpp"
#include "trainer/train_config.hpp"
#include "trainer/weight_average.hpp"

namespace meshlm {

namespace fs = std::filesystem;

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct MicroStep {
  double loss = 0;  // mean token loss of the micro-batch over all ranks
  long tokens = 0;  // predicted tokens over all ranks
};

OccupancyWeights occupancy_weights(const TrainConfig& t) { return {t.occupancy_near_weight, t.occupancy_kl_weight}; }

// The micro-batch's loss and the count it averages over (predicted tokens;
// occupancy queries for pretraining).
LossOutput batch_loss(MeshLM& model, const std::vector<Sample>& samples, const RunConfig& c) {
  if (c.train.occupancy()) {
    const OccupancyBatch b = to_occupancy_batch(samples, c.train.points);
    const OccupancyLoss l = occupancy_loss(model->point_encoder->shape(), b, occupancy_weights(c.train), c.train.occupancy_sample_posterior);
    LossOutput out;
    out.loss = l.loss;
    out.tokens = l.queries;
    return out;
  }
  const SampleBatch b = to_sample_batch(samples, c.train.points, c.train.packed(), c.model.has_reference());
  torch::Tensor face_ids;
  if (c.model.face_count_condition) face_ids = model->face_count_ids(b.faces, true);
  AutocastScope autocast(c.train.bfloat16());
  return sample_batch_loss(model, b, c.train.packed(), face_ids);
}

// Forward and backward of one micro-batch. Across ranks the loss is the
// token-weighted mean over the ranks' batches together, so that summed
// gradients equal one process's gradient on the concatenated batch.
MicroStep micro_step(MeshLM& model, const std::vector<Sample>& samples, const RunConfig& c, Distributed& dist) {
  MicroStep m;
  LossOutput out;
  if (!samples.empty()) {
    out = batch_loss(model, samples, c);
    m.tokens = out.tokens;
  }
  if (dist.world_size() == 1) {
    (out.loss / c.train.grad_accum).backward();
    m.loss = out.loss.item<double>();
    return m;
  }
  const double local = m.tokens > 0 ? out.loss.item<double>() * static_cast<double>(m.tokens) : 0.0;
  const std::vector<double> total = dist.all_reduce_sum({static_cast<double>(m.tokens), local});
  MESHLM_CHECK(total[0] > 0, "a micro-batch without tokens on every rank");
  if (m.tokens > 0) (out.loss * (static_cast<double>(m.tokens) / total[0] / c.train.grad_accum)).backward();
  m.loss = total[1] / total[0];
  m.tokens = static_cast<long>(total[0]);
  return m;
}

// Opens and reads through a dataset so that a missing, truncated or
// half-written file fails before the run folder is touched.
void check_dataset(const char* key, const std::string& path) {
  MESHLM_CHECK(fs::exists(path), key << ": " << path << ": no such dataset");
  try {
    DatasetReader(path).verify();
  } catch (const Error& e) {
    MESHLM_FAIL(key << ": " << e.what());
  }
}

// Values that only the data can show absurd: more points or queries per
// sample than the dataset stores, a batch larger than the whole split (a
// batch_size of 10^9 would otherwise reach the allocator).
void check_against_data(const RunConfig& c) {
  const DatasetReader data(c.train.train_data);
  MESHLM_CHECK(c.train.points <= data.points_per_mesh(),
               c.where.at("train.points") << " " << c.train.points << " is more than the " << data.points_per_mesh()
                                          << " points per mesh that " << c.train.train_data << " stores");
  MESHLM_CHECK(c.train.batch_size <= data.size(),
               c.where.at("train.batch_size") << " " << c.train.batch_size << " is more than the " << data.size()
                                              << " samples of " << c.train.train_data);
  if (c.train.occupancy())
    MESHLM_CHECK(c.train.occupancy_queries <= data.layout().occupancy_per_mesh(),
                 c.where.at("train.occupancy.queries") << " " << c.train.occupancy_queries << " is more than the "
                                                        << data.layout().occupancy_per_mesh() << " occupancy queries per mesh that "
                                                        << c.train.train_data << " stores");
}

// The loader settings for `data` under model.reference: its neighbours file
// (meshlm neighbours), references read from the training split. Unchanged
// without the option.
LoaderConfig with_references(LoaderConfig l, const RunConfig& c, const std::string& data) {
  if (!c.model.has_reference()) return l;
  const std::string& fit = l.reference_fit;
  const std::string table = fit == "none" ? neighbours_path_for(data) : fitted_neighbours_path_for(data, fit);
  const std::string references = fit == "none" ? c.train.train_data : fitted_references_path_for(data, fit);
  const bool training = data == c.train.train_data;
  const std::string make = "meshlm neighbours --data " + data + (training ? " --held-out EVAL.h5" : " --references " + c.train.train_data) +
                           (fit == "none" ? "" : " --retrieval-fit " + fit);
  MESHLM_CHECK(fs::exists(table), "model.reference: nearest: " << data << " has no neighbours file " << table << "; make it with: " << make);
  MESHLM_CHECK(fs::exists(references), "loader.reference_fit: " << fit << ": " << data << " has no fitted references " << references
                                                                 << "; make them with: " << make);
  l.reference_data = references;
  l.reference_table = ReferenceNeighbours::read(table);
  return l;
}

// The checkpoint to continue from, or "" to start (over). A folder that a
// kill stopped before its first checkpoint holds nothing to keep: it starts
// over, with --resume or without.
std::string choose_start(const TrainRunOptions& o) {
  const std::string latest = latest_checkpoint(o.run_dir);
  const fs::path dir(o.run_dir);
  if (!latest.empty()) {
    MESHLM_CHECK(o.resume, o.run_dir << ": already holds a run (newest checkpoint " << latest
                                     << "); pass --resume to continue it or choose another --run-dir");
    // A flipped bit or a truncated file in the newest checkpoint: go back to
    // the newest one that verifies, and say so.
    std::vector<std::string> refused;
    const std::string verified = newest_verified_checkpoint(o.run_dir, &refused);
    std::string list;
    for (const auto& r : refused) list += "\n  " + r;
    MESHLM_CHECK(!verified.empty(), o.run_dir << ": no checkpoint verifies:" << list);
    for (const auto& r : refused)
      std::fprintf(stderr, "%s\n  skipped: resuming from %s, the newest checkpoint that verifies\n", r.c_str(), verified.c_str());
    return verified;
  }
  const bool started = fs::exists(dir / "config.yaml") || fs::exists(dir / "metrics.jsonl");
  MESHLM_CHECK(!o.resume || fs::is_directory(dir), o.run_dir << ": no run to resume (no such folder)");
  if (started || o.resume)
    std::fprintf(stderr, "%s: no complete checkpoint (stopped before the first one): starting the run over\n",
                 o.run_dir.c_str());
  return "";
}

std::string without_first_line(const std::string& text) {
  const std::size_t end = text.find('\n');
  return end == std::string::npos ? "" : text.substr(end + 1);
}

// A resume reads the run's own config.yaml, the overrides on top (e.g.
// train.steps to extend it). A --config beside it must resolve to the same
// settings: an edited or another file would otherwise change the run
// halfway without a word (--override-config lets it, on purpose).
// The config this invocation reads, train.local_ranks as written there.
RunConfig read_run_config(const TrainRunOptions& o) {
  const fs::path own = fs::path(o.run_dir) / "config.yaml";
  if (!o.resume || !fs::exists(own)) {
    MESHLM_CHECK(!o.config.empty(), (o.resume ? o.run_dir + ": no config.yaml to resume from: pass --config"
                                              : std::string("train: no --config (it may be left out with --resume, "
                                                            "which reads RUN/config.yaml)")));
    return RunConfig::from_file(o.config, o.overrides);
  }
  RunConfig run = RunConfig::from_file(own.string(), o.overrides);
  std::ifstream in(own);
  std::string source_line;  // "# resolved from FILE": the run's first source, kept
  std::getline(in, source_line);
  if (source_line.rfind("# ", 0) == 0) run.resolved_yaml = source_line + "\n" + without_first_line(run.resolved_yaml);
  if (o.config.empty()) return run;
  RunConfig given = RunConfig::from_file(o.config, o.overrides);
  if (o.override_config) return given;
  // A --config that leaves local_ranks to auto agrees with the count the run's start chose.
  if (given.train.local_ranks == "auto") {
    std::vector<std::string> pinned = o.overrides;
    pinned.push_back("train.local_ranks=" + run.train.local_ranks);
    given = RunConfig::from_file(o.config, pinned);
  }
  const std::vector<std::string> differ =
      differing_settings(without_first_line(run.resolved_yaml), without_first_line(given.resolved_yaml));
  std::string list;
  for (const auto& d : differ) list += "\n  " + d;
  MESHLM_CHECK(differ.empty(), o.config << " sets " << differ.size() << " setting(s) otherwise than the run's "
                                        << own.string() << " (run -> --config):" << list
                                        << "\nleave out --config to continue the run as it was, or pass "
                                           "--override-config to continue it with "
                                        << o.config);
  return run;
}

// The last check, then the first write: the folder can be made and written;
// config.yaml replaced whole (written aside, then renamed).
void write_run_config(const std::string& run_dir, const std::string& yaml) {
  std::error_code ec;
  fs::create_directories(run_dir, ec);
  MESHLM_CHECK(!ec, run_dir << ": cannot create run folder: " << ec.message());
  write_file_atomically(fs::path(run_dir) / "config.yaml", yaml);
}

// The next micro-batch, starting new epochs as needed.
std::vector<Sample> next_batch(Loader& loader, TrainState& state, const RunConfig& c) {
  std::vector<Sample> samples;
  while (!loader.next(&samples)) {
    // An epoch that yields no batch at all would loop forever.
    MESHLM_CHECK(state.position_in_epoch > 0 || loader.stats().samples > 0,
                 c.train.train_data << ": every sample was dropped by the loader (" << loader.stats().dropped
                                    << " dropped: tokens / 9F reached loader.max_seq_ratio "
                                    << c.loader.max_seq_ratio << ", or longer than the model's positions); "
                                    << "for tokenizers without compression (naive, unsort) set "
                                    << "loader.max_seq_ratio above 1 and model.max_seq_ratio to 1");
    ++state.epoch;
    state.position_in_epoch = 0;
    loader.start_epoch(state.epoch);
  }
  state.position_in_epoch = loader.position();  // dropped samples count: resume continues after them
  return samples;
}

struct StepResult {
  double loss = 0, lr = 0;
  long tokens = 0;
};

// One optimizer step over train.grad_accum micro-batches, gradients summed
// over the ranks.
StepResult train_step(MeshLM& model, torch::optim::AdamW& optimizer, std::vector<torch::Tensor>& params, WeightAverage* average,
                      Loader& loader, TrainState& state, const RunConfig& c, Distributed& dist, const std::string& run_dir) {
  StepResult r;
  r.lr = learning_rate(c.train, state.step, state.tokens);
  for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamWOptions&>(group.options()).lr(r.lr);
  optimizer.zero_grad();
  double loss_sum = 0;
  for (int micro = 0; micro < c.train.grad_accum; ++micro) {
    const MicroStep m = micro_step(model, next_batch(loader, state, c), c, dist);
    loss_sum += m.loss;
    r.tokens += m.tokens;
  }
  if (dist.world_size() > 1) dist.all_reduce_gradients(params);
  r.loss = loss_sum / c.train.grad_accum;
  MESHLM_CHECK(std::isfinite(r.loss), "step " << state.step + 1 << ": loss is " << r.loss << "; stopping (the last good checkpoint is "
                                              << (latest_checkpoint(run_dir).empty() ? "none" : latest_checkpoint(run_dir)) << ")");
  if (c.train.grad_clip > 0) torch::nn::utils::clip_grad_norm_(params, c.train.grad_clip);
  optimizer.step();
  ++state.step;
  if (average) average->update(state.step);
  state.tokens += r.tokens;
  return r;
}

// Rank 0's record of the steps since its last log line: metrics.jsonl, the
// console, validation, loss.svg.
struct StepLog {
  std::chrono::steady_clock::time_point since = std::chrono::steady_clock::now();
  long tokens = 0, steps = 0;
};

void record_step(const StepResult& r, TrainState& state, bool last_step, MeshLM& model, WeightAverage* average,
                 const RunConfig& c, const LoaderConfig& validation, bool quiet, MetricsLog& metrics, StepLog& log) {
  log.tokens += r.tokens;
  ++log.steps;
  const bool log_now = state.step % c.train.log_every == 0 || last_step;
  const bool eval_now = !c.train.eval_data.empty() && (state.step % c.train.eval_every == 0 || last_step);
  MetricsLine line;
  line.step = state.step;
  line.loss = r.loss;
  line.lr = r.lr;
  line.train_tokens = state.tokens;
  if (log_now || eval_now) {
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - log.since).count();
    line.tokens_per_s = log.tokens / dt;
    line.seconds_per_step = dt / log.steps;
    line.precision = c.train.precision_used();
  }
  if (eval_now) {
    line.has_val = true;
    AveragedWeights averaged(average);  // validation scores what evaluation will read
    if (c.train.occupancy()) {
      const OccupancyScores scores = score_occupancy(model, c.train.eval_data, c.loader, c.train.eval_batches, c.train.points,
                                                     occupancy_weights(c.train));
      line.val_loss = scores.loss;
      line.val_iou = scores.iou;
      line.has_iou = true;
    } else {
      line.val_loss = teacher_forced_loss(model, c.train.eval_data, validation, c.train.eval_batches, c.train.points,
                                          c.train.bfloat16()).mean_loss;
      line.val_perplexity = std::exp(line.val_loss);
    }
    if (state.best_val_loss < 0 || line.val_loss < state.best_val_loss) {
      state.best_val_loss = line.val_loss;
      state.best_step = state.step;
    }
  }
  metrics.append(line);
  if (log_now || eval_now) {
    const double eta = line.seconds_per_step * static_cast<double>(c.train.steps - state.step);
    if (!quiet)
      std::printf("step %6ld  loss %.4f  lr %.2e  %.0f tok/s  %.2f s/step  ETA %.0f s%s\n", state.step, r.loss, r.lr,
                  line.tokens_per_s, line.seconds_per_step, eta,
                  line.has_val ? ("  val_loss " + std::to_string(line.val_loss) +
                                  (line.has_iou ? "  val_iou " + std::to_string(line.val_iou) : std::string()))
                                     .c_str()
                               : "");
    std::fflush(stdout);
    metrics.write_curve();
    log = StepLog{};
  }
}

// As read_run_config, with train.local_ranks auto pinned to 1: a training
// that nothing launched is one process, and its config.yaml says so.
RunConfig run_config_of(const TrainRunOptions& o) {
  RunConfig c = read_run_config(o);
  if (c.train.local_ranks != "auto") return c;
  TrainRunOptions one = o;
  one.overrides.push_back("train.local_ranks=1");
  return read_run_config(one);
}

}  // namespace

int local_ranks_of(const TrainRunOptions& o) {
  const RunConfig c = read_run_config(o);
  if (c.train.local_ranks != "auto") return c.train.local_rank_count();
  check_dataset("train.train_data", c.train.train_data);  // a missing file named by its key, as the run's start does
  const long samples = DatasetReader(c.train.train_data).size();
  return auto_local_ranks(c.train, c.model.decoder, static_cast<int>(std::thread::hardware_concurrency()), samples);
}

TrainSummary run_training(const TrainRunOptions& o, const ProbeHook& probe) {
  MESHLM_CHECK(!o.run_dir.empty(), "train: no run folder (--run-dir)");
  // Everything that can be wrong is checked before anything in the run
  // folder is written: a start that fails leaves an earlier run as it was.
  const RunConfig c = run_config_of(o);
  check_dataset("train.train_data", c.train.train_data);
  if (!c.train.eval_data.empty()) check_dataset("train.eval_data", c.train.eval_data);
  check_against_data(c);
  if (!c.train.probe_data.empty()) {
    check_dataset("train.probe.data", c.train.probe_data);
    MESHLM_CHECK(probe, "train.probe.data is set, but this trainer was started without a probe (meshlm train has one)");
  }
  if (!c.train.probe_seen_data.empty()) check_dataset("train.probe.seen_data", c.train.probe_seen_data);
  LoaderConfig shard = with_references(c.loader, c, c.train.train_data);  // this rank's share of the training split
  const LoaderConfig validation = c.train.eval_data.empty() ? c.loader : with_references(c.loader, c, c.train.eval_data);
  const DistributedEnv env = DistributedEnv::from_environment();
  // train.local_ranks: `meshlm train` started these ranks itself (apps/
  // train_command.cpp); anything else is a launch whose size would not match.
  const int local_ranks = c.train.local_rank_count();
  MESHLM_CHECK(local_ranks == 1 || (env.world_size == local_ranks && env.local_world_size == env.world_size),
               "train.local_ranks " << local_ranks << " in a group of " << env.world_size
                                    << " processes: meshlm train starts its local ranks itself; under meshlm launch use "
                                       "train.local_ranks: 1 and a per-process train.batch_size");
  // Rank 0 alone owns the run folder: config, metrics, checkpoints.
  const bool main_rank = env.rank == 0;
  std::string resume_from;
  if (main_rank) resume_from = choose_start(o);
  Distributed dist(env, c.distributed_timeout_s);
  // All ranks resume from the checkpoint rank 0 chose (a shared folder).
  resume_from = dist.broadcast_string(resume_from);
  MESHLM_CHECK(resume_from.empty() || fs::exists(resume_from),
               "rank " << env.rank << ": checkpoint " << resume_from << " is not visible here (the run folder must be shared)");

  // train.threads: 0 shares the machine with the other runs on it (see
  // machine_share.hpp); a fixed count is kept, for bit-reproducible runs.
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  std::optional<MachineShare> share;
  if (c.train.threads == 0) share.emplace(cores);
  // With local ranks, train.threads is the training's total.
  int threads = c.train.threads > 0 ? std::max(1, c.train.threads / local_ranks) : share->threads();
  torch::set_num_threads(threads);
  if (main_rank && !o.quiet && c.train.precision != c.train.precision_used())
    std::printf("train.precision %s: %s on this CPU (%s)\n", c.train.precision.c_str(), c.train.precision_used().c_str(),
                cpu_features().flags().c_str());
  if (main_rank && c.train.bfloat16()) {
    const std::string warning = bfloat16_warning("train.precision");
    if (!warning.empty()) std::fprintf(stderr, "%s\n", warning.c_str());
  }
  // Open for the whole run: each weight is packed again only when an optimizer step changed it.
  const StepPackedWeights step_packed(c.train.packed_weights);
  torch::manual_seed(c.train.seed);
  MeshLM model(c.model);
  model->train();
  // A pretrained encoder (before the run folder is touched: a wrong file fails here).
  if (resume_from.empty() && !c.model.encoder.init.empty()) load_encoder_weights(*model, c.model.encoder.init);
  if (resume_from.empty() && !c.train.init.empty()) load_all_weights(*model, c.train.init);
  // Pretraining optimizes the encoder alone; the decoder is not run.
  std::vector<torch::Tensor> params;
  for (auto& p : c.train.occupancy() ? model->point_encoder->parameters() : model->parameters())
    if (p.requires_grad()) params.push_back(p);
  torch::optim::AdamW optimizer(params, torch::optim::AdamWOptions(c.train.lr)
                                            .betas({c.train.betas[0], c.train.betas[1]})
                                            .weight_decay(c.train.weight_decay));
  const std::unique_ptr<WeightAverage> average =
      c.train.ema_decay > 0 ? std::make_unique<WeightAverage>(params, c.train.ema_decay) : nullptr;
  WeightAverage* const avg = average.get();
  TrainState state;
  if (!resume_from.empty()) state = load_checkpoint(resume_from, *model, optimizer, avg);  // the model's shape checked
  if (main_rank) write_run_config(o.run_dir, c.resolved_yaml);
  dist.broadcast_parameters(params);

  shard.rank = env.rank;
  shard.world_size = env.world_size;
  shard.batch_size = c.train.batch_size / local_ranks;  // local ranks share batch_size
  Loader loader(c.train.train_data, shard);
  MESHLM_CHECK(loader.samples_per_epoch() > 0, c.train.train_data << ": no samples");
  loader.start_epoch(state.epoch, state.position_in_epoch);
  std::optional<MetricsLog> metrics;
  if (main_rank) metrics.emplace(o.run_dir, state.step);
  g_stop = 0;
  auto old_int = std::signal(SIGINT, on_signal);
  auto old_term = std::signal(SIGTERM, on_signal);

  TrainSummary summary;
  summary.run_dir = o.run_dir;
  StepLog log;
  const long start_step = state.step;
  bool stop = false;
  while (!c.train.budget_spent(state.step, state.tokens) && !stop) {
    const auto step_start = std::chrono::steady_clock::now();
    if (share) {
      const int now = share->threads();  // one look at the registry per step
      if (now != threads) torch::set_num_threads(threads = now);
    }
    const StepResult r = train_step(model, optimizer, params, avg, loader, state, c, dist, o.run_dir);
    const bool last_step = c.train.budget_spent(state.step, state.tokens);
    summary.last_loss = r.loss;
    // Summed over the ranks so that every rank stops after the same step.
    const bool local_stop = g_stop || (o.stop_after > 0 && state.step - start_step >= o.stop_after);
    stop = dist.all_reduce_sum({local_stop ? 1.0 : 0.0})[0] > 0;
    if (!main_rank) continue;
    record_step(r, state, last_step, model, avg, c, validation, o.quiet, *metrics, log);
    state.train_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - step_start).count();
    const bool probe_now = !c.train.probe_data.empty() &&
                           (last_step || state.step % (c.train.probe_every > 0 ? c.train.probe_every : c.train.checkpoint_every) == 0);
    if (state.step % c.train.checkpoint_every == 0 || last_step || stop || probe_now) {
      summary.last_checkpoint = save_checkpoint(o.run_dir, *model, optimizer, state, avg);
      prune_checkpoints(o.run_dir, c.train.keep_last, state.best_step);
    }
    if (probe_now) {
      ProbeRequest p;
      p.run_dir = o.run_dir;
      p.checkpoint = summary.last_checkpoint;
      p.data = c.train.probe_data;
      p.step = state.step;
      p.train_seconds = state.train_seconds;
      p.shapes = c.train.probe_shapes;
      p.samples = c.train.probe_samples;
      p.greedy = c.train.probe_greedy;
      if (c.model.has_reference()) {
        p.retrieval = c.train.train_data;  // the probe's references, fitted as training fits them
        p.retrieval_fit = c.loader.reference_fit;
      }
      p.threads = threads;
      probe(p);
      if (!c.train.probe_seen_data.empty()) {
        p.data = c.train.probe_seen_data;
        p.set = "seen";
        probe(p);
      }
      torch::set_num_threads(threads);  // the probe may have set its own
      model->train();
    }
  }
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  summary.interrupted = !c.train.budget_spent(state.step, state.tokens);
  summary.steps = state.step - start_step;
  summary.best_val_loss = state.best_val_loss;
  if (metrics) metrics->write_curve();
  return summary;
}

}  // namespace meshlm
