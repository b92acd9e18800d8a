// meshlm self-sample: a model's best samples on training clouds, soups
// dropped, written after the real meshes into one training file.
#include <cstdio>

#include "apps/commands.hpp"
#include "apps/renamed_flags.hpp"
#include "apps/sampling_flags.hpp"
#include "apps/torch_commands.hpp"
#include "eval/self_sample.hpp"

namespace meshlm::cli {

std::function<int()> add_self_sample_command(CLI::App& app) {
  auto o = std::make_shared<SelfSampleOptions>();
  o->sampling.candidates = 16;
  CLI::App* sub = app.add_subcommand("self-sample", torch_command_description("self-sample"));
  sub->add_option("--checkpoint", o->checkpoint, "the model that samples: run folder, checkpoint folder or model file")
      ->required();
  sub->add_option("--prompts", o->prompts, "training-split .h5 whose clouds are the prompts")->required();
  sub->add_option("--real", o->real, "the real training meshes (.h5): copied first, and the soup limits' reference")->required();
  sub->add_option("--held-out", o->held_out, "held-out .h5 files: a prompt with one of their uids is refused");
  sub->add_option("--out", o->out, "the mixed training file (.h5)")->required();
  sub->add_option("--quantile", o->quantile, "soup limits: this quantile of the real meshes' boundary-edge and near-miss shares")
      ->capture_default_str();
  sub->add_option("--limit", o->limit, "prompts used (0: all)")->capture_default_str();
  sub->add_option("--batch", o->batch, "decoder rows generated together (prompts x candidates)")->capture_default_str();
  sub->add_option(flag_names("self-sample", "--num-points"), o->points, "encoder points per prompt (0: the run's train.points)")->capture_default_str();
  sub->add_option("--threads", o->threads, "threads (0: all cores)")->capture_default_str();
  add_sampling_flags(sub, &o->sampling, "sampling seed (prompt i uses seed + i, its candidate c seed + i + c * 2^24)");
  sub->add_flag("--quiet", [o](std::int64_t) { o->progress = false; }, "no line per prompt");
  return [o] {
    warn_if_emulated_bf16(o->sampling);
    const SelfSampleSummary s = run_self_sample(*o);
    std::printf("self-sample: %ld prompts, %ld kept, %ld soups dropped (limits: boundary edges %.3f, near misses %.3f), "
                "%ld without a mesh; wrote %s: %ld real + %ld kept records\n",
                s.prompts, s.kept, s.soups, s.limits.boundary_edges, s.limits.near_misses, s.no_mesh, o->out.c_str(), s.real,
                s.kept);
    return 0;
  };
}

}  // namespace meshlm::cli
