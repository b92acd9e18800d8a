// meshlm train: one config-driven training run.
#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "apps/commands.hpp"
#include "apps/launch.hpp"
#include "apps/torch_commands.hpp"
#include "eval/run_probe.hpp"
#include "trainer/train_config.hpp"
#include "trainer/trainer.hpp"

namespace meshlm::cli {

std::function<int()> add_train_command(CLI::App& app) {
  auto o = std::make_shared<TrainRunOptions>();
  CLI::App* sub = app.add_subcommand("train", torch_command_description("train"));
  sub->add_option("--config", o->config, "run config (configs/train/*.yaml); with --resume, RUN/config.yaml when left out");
  sub->add_option("--run-dir", o->run_dir, "run folder (config, metrics.jsonl, loss.svg, checkpoints/)")->required();
  sub->add_flag("--resume", o->resume, "continue the run in --run-dir from its newest checkpoint, with its own config.yaml");
  sub->add_flag("--override-config", o->override_config,
                "with --resume: continue with --config's settings where they differ from the run's config.yaml");
  sub->add_flag("--quiet", o->quiet, "no console log lines");
  sub->add_option("--stop-after", o->stop_after, "stop with a checkpoint after N steps of this invocation (resume later)");
  sub->add_option("overrides", o->overrides, "section.key=value settings, e.g. train.steps=50");
  std::string settings = "\nSettings of a run config (section.key=value; the default after '='):\n";
  for (const SettingRow& row : run_config_settings()) {
    std::string entry = "  " + row.key + "=" + (row.value.empty() ? "\"\"" : row.value);
    entry.resize(std::max<std::size_t>(entry.size() + 1, 44), ' ');
    settings += entry + row.doc + "\n";
  }
  sub->footer(settings);
  return [o] {
    // train.local_ranks > 1: this process starts the ranks (this command
    // again, with torchrun's variables) and waits for them, as launch does.
    if (std::getenv("WORLD_SIZE") == nullptr) {
      const int ranks = local_ranks_of(*o);
      // auto resolved once, here: the ranks and the run's config.yaml carry the count.
      o->overrides.push_back("train.local_ranks=" + std::to_string(ranks));
      if (ranks > 1) {
        if (!o->quiet) std::printf("train: %d local ranks (processes of this machine sharing train.batch_size)\n", ranks);
        LaunchOptions l;
        l.nproc = ranks;
        l.master_port = free_local_port();
        l.command = {"train", "--run-dir", o->run_dir};
        if (!o->config.empty()) l.command.insert(l.command.end(), {"--config", o->config});
        if (o->resume) l.command.push_back("--resume");
        if (o->override_config) l.command.push_back("--override-config");
        if (o->quiet) l.command.push_back("--quiet");
        if (o->stop_after > 0) l.command.insert(l.command.end(), {"--stop-after", std::to_string(o->stop_after)});
        l.command.insert(l.command.end(), o->overrides.begin(), o->overrides.end());
        return run_launch(l);
      }
    }
    // train.probe.*: the generations on held-out shapes, scored as eval scores them.
    const TrainSummary s = run_training(*o, run_probe);
    std::printf("%s after %ld steps: last loss %.4f%s\n", s.interrupted ? "interrupted" : "finished", s.steps, s.last_loss,
                s.best_val_loss >= 0 ? (", best val loss " + std::to_string(s.best_val_loss)).c_str() : "");
    std::printf("run folder %s (metrics.jsonl, loss.svg), last checkpoint %s\n", s.run_dir.c_str(), s.last_checkpoint.c_str());
    return 0;
  };
}

}  // namespace meshlm::cli
