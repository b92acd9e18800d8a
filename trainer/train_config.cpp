#include "trainer/train_config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <set>
#include <stdexcept>

#include "core/error.hpp"
#include "core/settings_table.hpp"

namespace meshlm {

TrainConfig TrainConfig::read(ConfigReader r) {
  TrainConfig c;
  read_settings(r, [&](auto&& f) { for_each_setting(c, f); });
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
  const int ranks = local_rank_count();  // refuses anything but auto or a positive count
  MESHLM_CHECK(batch_size % ranks == 0, "train.batch_size (" << batch_size << ") must be a multiple of train.local_ranks ("
                                                             << ranks << "): each process takes batch_size / local_ranks");
  MESHLM_CHECK(ranks == 1 || tokens_per_batch == 0,
               "train.local_ranks " << local_ranks << " with train.tokens_per_batch: a token budget works with one process only so "
                                    "far (use train.batch_size with train.pack: true)");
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

int TrainConfig::local_rank_count() const {
  if (local_ranks == "auto") return 1;
  std::size_t used = 0;
  int n = 0;
  try {
    n = std::stoi(local_ranks, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  MESHLM_CHECK(used == local_ranks.size() && n >= 1,
               "train.local_ranks must be auto or at least 1 (1: one process), got '" << local_ranks << "'");
  return n;
}

long decoder_weights(const DecoderConfig& d) {
  const long h = d.hidden;
  return static_cast<long>(d.layers) * (4 * h * h + 2 * h * d.ffn);
}

int auto_local_ranks(const TrainConfig& t, const DecoderConfig& decoder, int cores, long samples) {
  if (t.tokens_per_batch > 0 || t.occupancy() || decoder_weights(decoder) >= kOneProcessDecoderWeights) return 1;
  const int threads = t.threads > 0 ? t.threads : cores;
  for (int n = std::min(threads, t.batch_size); n > 1; --n)
    if (t.batch_size % n == 0 && samples >= n) return n;
  return 1;
}

namespace {

// config.yaml of a run: every setting it was read with, defaults included,
// so that the run folder alone says how it was trained and reads back to
// the same run (test: every key the readers ask for is in it).
std::string run_config_yaml(const RunConfig& c) {
  const TrainConfig& t = c.train;
  YAML::Emitter y;
  y << YAML::BeginMap << YAML::Key << "train" << YAML::Value << YAML::BeginMap;
  emit_settings(y, [&](auto&& f) { TrainConfig::for_each_setting(t, f); }, [&](const std::string& section, const char* key) {
    if (!section.empty() || std::string(key) != "precision") return std::string();
    const CpuFeatures& cpu = cpu_features();
    return t.precision_used() + " on " + (cpu.model_name.empty() ? "this CPU" : cpu.model_name) + " (" + cpu.flags() + ")";
  });
  y << YAML::EndMap << YAML::Key << "loader" << YAML::Value << YAML::BeginMap;
  emit_settings(y, [&](auto&& f) { LoaderConfig::for_each_setting(c.loader, f); });
  y << YAML::EndMap << YAML::Key << "distributed" << YAML::Value << YAML::BeginMap;
  emit_settings(y, [&](auto&& f) { RunConfig::for_each_distributed_setting(c, f); });
  y << YAML::EndMap << YAML::EndMap;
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
  read_settings(distributed, [&](auto&& f) { for_each_distributed_setting(c, f); });
  MESHLM_CHECK(c.distributed_timeout_s > 0, distributed.where("timeout_s") << " must be a positive number of seconds");
  r.finish();
  if (c.train.occupancy()) {
    MESHLM_CHECK(c.model.encoder.occupancy_decoder,
                 path << ": train.objective occupancy needs model.encoder.occupancy_decoder: true");
    MESHLM_CHECK(c.model.encoder.trainable, path << ": train.objective occupancy needs model.encoder.trainable: true");
  }
  MESHLM_CHECK(!c.model.has_reference() || c.train.packed(),
               path << ": model.reference: nearest needs train.pack: true (references make prefixes of different lengths)");
  c.loader.occupancy = c.train.occupancy();
  c.loader.occupancy_queries = c.train.occupancy_queries;
  const LoaderConfig fed = c.model.loader_settings();
  c.loader.tokenizer = fed.tokenizer;
  c.loader.tokenizer_options = fed.tokenizer_options;
  c.loader.prefix_tokens = fed.prefix_tokens;
  c.loader.max_tokens = fed.max_tokens;
  c.loader.reference = fed.reference;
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

std::vector<SettingRow> run_config_settings() {
  RunConfig c;
  std::vector<SettingRow> rows = list_settings("model", [&](auto&& f) { ModelConfig::for_each_setting(c.model, f); });
  for (auto part : {list_settings("train", [&](auto&& f) { TrainConfig::for_each_setting(c.train, f); }),
                    list_settings("loader", [&](auto&& f) { LoaderConfig::for_each_setting(c.loader, f); }),
                    list_settings("distributed", [&](auto&& f) { RunConfig::for_each_distributed_setting(c, f); })})
    rows.insert(rows.end(), part.begin(), part.end());
  return rows;
}

std::vector<std::string> differing_settings(const std::string& yaml_a, const std::string& yaml_b) {
  std::vector<std::string> out;
  collect_differences(YAML::Load(yaml_a), YAML::Load(yaml_b), "", &out);
  return out;
}

}  // namespace meshlm
