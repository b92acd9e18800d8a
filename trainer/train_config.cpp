#include "trainer/train_config.hpp"

#include <yaml-cpp/yaml.h>

#include <set>

#include "core/error.hpp"

namespace meshlm {

TrainConfig TrainConfig::read(ConfigReader r) {
  TrainConfig c;
  c.train_data = r.get("train_data", c.train_data);
  c.eval_data = r.get("eval_data", c.eval_data);
  c.steps = r.get("steps", c.steps);
  c.max_tokens = r.get("max_tokens", c.max_tokens);
  c.batch_size = r.get("batch_size", c.batch_size);
  c.pack = r.get("pack", c.pack);
  c.tokens_per_batch = r.get("tokens_per_batch", c.tokens_per_batch);
  c.grad_accum = r.get("grad_accum", c.grad_accum);
  c.points = r.get("points", c.points);
  c.lr = r.get("lr", c.lr);
  c.warmup_start_lr = r.get("warmup_start_lr", c.warmup_start_lr);
  c.min_lr = r.get("min_lr", c.min_lr);
  c.warmup_steps = r.get("warmup_steps", c.warmup_steps);
  c.weight_decay = r.get("weight_decay", c.weight_decay);
  const std::vector<double> betas = r.get("betas", std::vector<double>{c.betas[0], c.betas[1]});
  MESHLM_CHECK(betas.size() == 2, r.where("betas") << ": needs two numbers");
  c.betas = {betas[0], betas[1]};
  c.grad_clip = r.get("grad_clip", c.grad_clip);
  c.ema_decay = r.get("ema_decay", c.ema_decay);
  c.eval_every = r.get("eval_every", c.eval_every);
  c.eval_batches = r.get("eval_batches", c.eval_batches);
  c.log_every = r.get("log_every", c.log_every);
  c.checkpoint_every = r.get("checkpoint_every", c.checkpoint_every);
  c.keep_last = r.get("keep_last", c.keep_last);
  c.seed = r.get("seed", c.seed);
  c.threads = r.get("threads", c.threads);
  c.precision = r.get("precision", c.precision);
  c.objective = r.get("objective", c.objective);
  ConfigReader occupancy = r.child("occupancy");
  c.occupancy_near_weight = occupancy.get("near_weight", c.occupancy_near_weight);
  c.occupancy_kl_weight = occupancy.get("kl_weight", c.occupancy_kl_weight);
  c.occupancy_queries = occupancy.get("queries", c.occupancy_queries);
  c.occupancy_sample_posterior = occupancy.get("sample_posterior", c.occupancy_sample_posterior);
  ConfigReader probe = r.child("probe");
  c.probe_data = probe.get("data", c.probe_data);
  c.probe_shapes = probe.get("shapes", c.probe_shapes);
  c.probe_every = probe.get("every", c.probe_every);
  c.probe_samples = probe.get("samples", c.probe_samples);
  c.probe_greedy = probe.get("greedy", c.probe_greedy);
  c.probe_seen_data = probe.get("seen_data", c.probe_seen_data);
  c.init = r.get("init", c.init);
  if (c.probe_seen_data == "train") c.probe_seen_data = c.train_data;
  c.validate();
  return c;
}

void TrainConfig::validate() const {
  MESHLM_CHECK(!train_data.empty(), "train.train_data: no training dataset given");
  MESHLM_CHECK(steps > 0 && batch_size > 0 && grad_accum > 0 && points > 0, "train.steps, batch_size, grad_accum and points must be positive");
  MESHLM_CHECK(lr > 0 && min_lr >= 0 && min_lr <= lr && warmup_start_lr >= 0, "train.lr / min_lr / warmup_start_lr out of range");
  MESHLM_CHECK(warmup_steps >= 0 && weight_decay >= 0 && grad_clip >= 0, "train.warmup_steps, weight_decay, grad_clip must not be negative");
  MESHLM_CHECK(betas[0] >= 0 && betas[0] < 1 && betas[1] >= 0 && betas[1] < 1, "train.betas must be in [0, 1)");
  MESHLM_CHECK(eval_every > 0 && log_every > 0 && checkpoint_every > 0 && keep_last >= 1 && eval_batches > 0,
               "train.eval_every, log_every, checkpoint_every, eval_batches, keep_last must be positive");
  MESHLM_CHECK(ema_decay >= 0 && ema_decay < 1, "train.ema_decay must be in [0, 1) (0: no weight average), got " << ema_decay);
  MESHLM_CHECK(threads >= 0, "train.threads must not be negative");
  MESHLM_CHECK(max_tokens >= 0, "train.max_tokens must not be negative (0: no token budget)");
  MESHLM_CHECK(tokens_per_batch >= 0, "train.tokens_per_batch must not be negative (0: batch_size samples)");
  resolve_precision(precision, "train.precision");  // throws on anything but auto, float32, bfloat16
  MESHLM_CHECK(objective == "mesh" || objective == "occupancy",
               "train.objective must be mesh or occupancy, got '" << objective << "'");
  MESHLM_CHECK(occupancy_near_weight >= 0 && occupancy_kl_weight >= 0 && occupancy_queries >= 0,
               "train.occupancy.near_weight (" << occupancy_near_weight << "), kl_weight (" << occupancy_kl_weight
                                               << ") and queries (" << occupancy_queries << ") must not be negative");
  MESHLM_CHECK(probe_shapes > 0 && probe_every >= 0 && probe_samples > 0,
               "train.probe.shapes and samples must be positive, train.probe.every not negative (0: every checkpoint)");
  MESHLM_CHECK(probe_data.empty() || !occupancy(), "train.probe generates meshes; train.objective occupancy has no decoder to run");
  MESHLM_CHECK(probe_seen_data.empty() || !probe_data.empty(),
               "train.probe.seen_data needs train.probe.data: the seen curve is drawn beside the held-out one");
  MESHLM_CHECK(!occupancy() || !packed(), "train.objective occupancy does not pack (train.pack, train.tokens_per_batch)");
}

namespace {

// config.yaml of a run: every setting it was read with, defaults included,
// so that the run folder alone says how it was trained and reads back to
// the same run (test: every key the readers ask for is in it).
std::string run_config_yaml(const RunConfig& c) {
  const TrainConfig& t = c.train;
  YAML::Emitter y;
  y << YAML::BeginMap << YAML::Key << "train" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "train_data" << YAML::Value << t.train_data << YAML::Key << "eval_data" << YAML::Value << t.eval_data;
  y << YAML::Key << "steps" << YAML::Value << t.steps << YAML::Key << "max_tokens" << YAML::Value << t.max_tokens;
  y << YAML::Key << "batch_size" << YAML::Value << t.batch_size << YAML::Key << "pack" << YAML::Value << t.pack;
  y << YAML::Key << "tokens_per_batch" << YAML::Value << t.tokens_per_batch << YAML::Key << "grad_accum" << YAML::Value << t.grad_accum;
  y << YAML::Key << "points" << YAML::Value << t.points;
  y << YAML::Key << "lr" << YAML::Value << t.lr << YAML::Key << "warmup_start_lr" << YAML::Value << t.warmup_start_lr;
  y << YAML::Key << "min_lr" << YAML::Value << t.min_lr << YAML::Key << "warmup_steps" << YAML::Value << t.warmup_steps;
  y << YAML::Key << "weight_decay" << YAML::Value << t.weight_decay;
  y << YAML::Key << "betas" << YAML::Value << YAML::Flow << YAML::BeginSeq << t.betas[0] << t.betas[1] << YAML::EndSeq;
  y << YAML::Key << "grad_clip" << YAML::Value << t.grad_clip << YAML::Key << "ema_decay" << YAML::Value << t.ema_decay;
  y << YAML::Key << "eval_every" << YAML::Value << t.eval_every << YAML::Key << "eval_batches" << YAML::Value << t.eval_batches;
  y << YAML::Key << "log_every" << YAML::Value << t.log_every << YAML::Key << "checkpoint_every" << YAML::Value << t.checkpoint_every;
  y << YAML::Key << "keep_last" << YAML::Value << t.keep_last << YAML::Key << "seed" << YAML::Value << t.seed;
  y << YAML::Key << "threads" << YAML::Value << t.threads << YAML::Key << "precision" << YAML::Value << t.precision
    << YAML::Comment(t.precision_used() + " on " + (cpu_features().model_name.empty() ? "this CPU" : cpu_features().model_name) +
                     " (" + cpu_features().flags() + ")");
  y << YAML::Key << "objective" << YAML::Value << t.objective << YAML::Key << "init" << YAML::Value << t.init;
  y << YAML::Key << "occupancy" << YAML::Value << YAML::Flow << YAML::BeginMap;
  y << YAML::Key << "near_weight" << YAML::Value << t.occupancy_near_weight << YAML::Key << "kl_weight" << YAML::Value
    << t.occupancy_kl_weight;
  y << YAML::Key << "queries" << YAML::Value << t.occupancy_queries << YAML::Key << "sample_posterior" << YAML::Value
    << t.occupancy_sample_posterior << YAML::EndMap;
  y << YAML::Key << "probe" << YAML::Value << YAML::Flow << YAML::BeginMap;
  y << YAML::Key << "data" << YAML::Value << t.probe_data << YAML::Key << "shapes" << YAML::Value << t.probe_shapes;
  y << YAML::Key << "every" << YAML::Value << t.probe_every << YAML::Key << "samples" << YAML::Value << t.probe_samples;
  y << YAML::Key << "greedy" << YAML::Value << t.probe_greedy << YAML::Key << "seen_data" << YAML::Value << t.probe_seen_data
    << YAML::EndMap;
  y << YAML::EndMap;
  const LoaderConfig& l = c.loader;
  y << YAML::Key << "loader" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "shuffle" << YAML::Value << l.shuffle << YAML::Key << "resample_points" << YAML::Value << l.resample_points;
  y << YAML::Key << "max_seq_ratio" << YAML::Value << l.max_seq_ratio << YAML::Key << "prefetch" << YAML::Value << l.prefetch;
  y << YAML::Key << "augment" << YAML::Value << YAML::Flow << YAML::BeginMap;
  y << YAML::Key << "enabled" << YAML::Value << l.augment << YAML::Key << "scale_min" << YAML::Value << l.scale_min;
  y << YAML::Key << "scale_max" << YAML::Value << l.scale_max << YAML::Key << "rotate" << YAML::Value << l.rotate;
  y << YAML::Key << "shift_scale" << YAML::Value << l.shift_scale << YAML::EndMap << YAML::EndMap;
  y << YAML::Key << "distributed" << YAML::Value << YAML::BeginMap << YAML::Key << "timeout_s" << YAML::Value
    << c.distributed_timeout_s << YAML::EndMap << YAML::EndMap;
  return "# resolved from " + c.source + "\n" + c.model.to_yaml() + "\n" + y.c_str() + "\n";
}

}  // namespace

RunConfig RunConfig::from_file(const std::string& path, const std::vector<std::string>& overrides) {
  ConfigReader r = ConfigReader::from_file(path, overrides);
  return read(r);
}

RunConfig RunConfig::read(ConfigReader& r) {
  RunConfig c;
  const std::string path = r.file();
  c.source = path;
  c.model = ModelConfig::read(r.child("model"));
  ConfigReader train = r.child("train");
  c.train = TrainConfig::read(train);
  for (const char* key : {"points", "batch_size", "max_tokens", "tokens_per_batch"})
    c.where[std::string("train.") + key] = train.where(key);
  c.where["train.occupancy.queries"] = train.where("occupancy.queries");  // not child(): a second reader would leave the first one's keys unread
  c.loader = LoaderConfig::read(r.child("loader"));
  ConfigReader distributed = r.child("distributed");
  c.distributed_timeout_s = distributed.get("timeout_s", c.distributed_timeout_s);
  MESHLM_CHECK(c.distributed_timeout_s > 0, distributed.where("timeout_s") << " must be a positive number of seconds");
  r.finish();
  if (c.train.occupancy()) {
    MESHLM_CHECK(c.model.encoder.occupancy_decoder,
                 path << ": train.objective occupancy needs model.encoder.occupancy_decoder: true");
    MESHLM_CHECK(c.model.encoder.trainable, path << ": train.objective occupancy needs model.encoder.trainable: true");
  }
  c.loader.occupancy = c.train.occupancy();
  c.loader.occupancy_queries = c.train.occupancy_queries;
  const LoaderConfig fed = c.model.loader_settings();
  c.loader.tokenizer = fed.tokenizer;
  c.loader.tokenizer_options = fed.tokenizer_options;
  c.loader.prefix_tokens = fed.prefix_tokens;
  c.loader.max_tokens = fed.max_tokens;
  c.loader.batch_size = c.train.batch_size;
  c.loader.tokens_per_batch = c.train.tokens_per_batch;
  MESHLM_CHECK(c.train.tokens_per_batch == 0 || c.train.tokens_per_batch >= c.model.max_positions(),
               c.where.at("train.tokens_per_batch") << " " << c.train.tokens_per_batch << " is below the model's " << c.model.max_positions()
                                         << " positions: the longest sample would not fit");
  MESHLM_CHECK(c.train.max_tokens == 0 || c.train.tokens_per_batch == 0 || c.train.max_tokens >= c.train.tokens_per_batch,
               c.where.at("train.max_tokens") << " " << c.train.max_tokens << " is below one batch's "
                                              << c.train.tokens_per_batch << " tokens (train.tokens_per_batch)");
  c.loader.seed = c.train.seed;
  c.resolved_yaml = run_config_yaml(c);
  return c;
}

namespace {

void collect_differences(const YAML::Node& a, const YAML::Node& b, const std::string& path, std::vector<std::string>* out) {
  if (a && b && a.IsMap() && b.IsMap()) {
    std::set<std::string> keys;
    for (const auto& kv : a) keys.insert(kv.first.as<std::string>());
    for (const auto& kv : b) keys.insert(kv.first.as<std::string>());
    for (const std::string& k : keys) collect_differences(a[k], b[k], path.empty() ? k : path + "." + k, out);
    return;
  }
  auto text = [](const YAML::Node& n) {
    if (!n) return std::string("(none)");
    YAML::Emitter e;
    e << YAML::Flow << n;
    return std::string(e.c_str());
  };
  const std::string ta = text(a), tb = text(b);
  if (ta != tb) out->push_back(path + ": " + ta + " -> " + tb);
}

}  // namespace

std::vector<std::string> differing_settings(const std::string& yaml_a, const std::string& yaml_b) {
  std::vector<std::string> out;
  collect_differences(YAML::Load(yaml_a), YAML::Load(yaml_b), "", &out);
  return out;
}

}  // namespace meshlm
