// meshlm prepare: asset folders -> train.h5 / eval.h5 + report.json.
// meshlm merge-datasets: shard files of `prepare --shard i/n` -> one split.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "apps/renamed_flags.hpp"
#include "core/error.hpp"
#include "data/prepare/prepare.hpp"
#include "data/prepare/select_records.hpp"

namespace meshlm::cli {
namespace {

void print_summary(const PrepareReport& r) {
  std::printf("\nseen %ld   kept %ld (train %ld, eval %ld)   %.1f s (%.2f assets/s)\n", r.seen, r.kept, r.train, r.eval,
              r.seconds, r.seconds > 0 ? r.seen / r.seconds : 0.0);
  for (const auto& [reason, n] : r.rejected) std::printf("  rejected %-22s %ld\n", reason.c_str(), n);
  for (const auto& o : r.outputs) std::printf("  wrote %s\n", o.c_str());
}

}  // namespace

std::function<int()> add_prepare_command(CLI::App& app) {
  struct Options {
    std::string config, output, shard;
    std::vector<std::string> inputs, overrides;
    bool quiet = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("prepare", "Turn asset folders into HDF5 datasets (filters, dedup, SDF check, points)");
  sub->add_option("--config", o->config, "data config (configs/data/*.yaml)")->required();
  sub->add_option("--input", o->inputs, "asset folder or file (repeatable; replaces data.inputs)");
  sub->add_option(flag_names("prepare", "--out"), o->output, "output folder (replaces data.output)");
  sub->add_option("--shard", o->shard, "i/n: prepare only shard i of n (then merge-datasets)");
  sub->add_flag("--quiet", o->quiet, "no progress bar");
  sub->add_option("overrides", o->overrides, "key=value settings, e.g. data.sdf.threshold=0.03");
  return [o] {
    ConfigReader r = ConfigReader::from_file(o->config, o->overrides);
    PrepareConfig c = PrepareConfig::read(r.child("data"));
    r.finish();
    if (!o->inputs.empty()) c.inputs = o->inputs;
    if (!o->output.empty()) c.output = o->output;
    if (!o->shard.empty()) {
      MESHLM_CHECK(std::sscanf(o->shard.c_str(), "%d/%d", &c.shard_index, &c.shard_count) == 2,
                   "--shard must look like i/n, got '" << o->shard << "'");
    }
    c.progress = !o->quiet;
    print_summary(run_prepare(c));
    std::printf("  report %s/report.json\n", c.output.c_str());
    return 0;
  };
}

std::function<int()> add_merge_datasets_command(CLI::App& app) {
  struct Options {
    std::string output;
    std::vector<std::string> inputs;
    int eval_size = 4000;
    std::uint64_t seed = 0;
    double tolerance = 1e-3;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("merge-datasets", "Join prepare shard files into train.h5 / eval.h5");
  sub->add_option(flag_names("merge-datasets", "--out"), o->output, "output folder")->required();
  sub->add_option("--eval-size", o->eval_size, "held-out meshes (at most a fifth of the kept ones)")->capture_default_str();
  sub->add_option("--seed", o->seed, "seed of the train / eval split")->capture_default_str();
  sub->add_option("--dedup-tolerance", o->tolerance, "duplicates: same counts and sorted vertices within this in every coordinate (the mesh spans 1)")
      ->capture_default_str();
  sub->add_option("inputs", o->inputs, "shard .h5 files")->required();
  return [o] {
    print_summary(merge_datasets(o->inputs, o->output, o->eval_size, o->seed, o->tolerance));
    return 0;
  };
}

std::function<int()> add_select_records_command(CLI::App& app) {
  struct Options {
    std::string input, output;
    RecordFilter filter;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("select-records", "Copy a prepared file's records within a face-count range (its split kept)");
  sub->add_option(flag_names("select-records", "--data"), o->input, "prepared .h5 (train.h5 or eval.h5)")->required();
  sub->add_option(flag_names("select-records", "--out"), o->output, "new .h5")->required();
  sub->add_option("--min-faces", o->filter.min_faces, "fewest faces kept")->capture_default_str();
  sub->add_option("--max-faces", o->filter.max_faces, "most faces kept (0: no bound)")->capture_default_str();
  sub->add_option("--limit", o->filter.limit, "keep at most this many, in file order (0: all)")->capture_default_str();
  return [o] {
    const SelectReport r = select_records(o->input, o->output, o->filter);
    std::printf("kept %ld of %ld records: %s\n", r.kept, r.read, o->output.c_str());
    return 0;
  };
}

}  // namespace meshlm::cli
