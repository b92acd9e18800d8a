// meshlm sweep: train and evaluate every variant of a sweep config, one table.
#include <cstdio>

#include "apps/commands.hpp"
#include "apps/torch_commands.hpp"
#include "core/child_process.hpp"
#include "sweep/sweep.hpp"

namespace meshlm::cli {

std::function<int()> add_sweep_command(CLI::App& app) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* sub = app.add_subcommand("sweep", torch_command_description("sweep"));
  sub->add_option("--config", o->config, "sweep config")->required();
  sub->add_option("--parallel", o->parallel, "variants run at once")->capture_default_str();
  sub->add_option("--threads", o->threads, "threads per child process (0: cores / parallel)")->capture_default_str();
  sub->add_flag("--quiet", o->quiet, "no progress lines");
  sub->add_option("--variants", o->variants, "run only these variants (comma-separated names) and their trainings")
      ->delimiter(',');
  return [o] {
    o->meshlm = current_executable();
    const SweepResult r = run_sweep(*o);
    std::printf("%s", r.table_md.c_str());
    return 0;
  };
}

}  // namespace meshlm::cli
