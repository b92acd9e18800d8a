// meshlm eval: a checkpoint -> generations for an eval split -> metrics and a report.
#include <cstdio>
#include <filesystem>

#include "apps/commands.hpp"
#include "apps/sampling_flags.hpp"
#include "apps/torch_commands.hpp"
#include "data/mesh/point_cloud.hpp"
#include "eval/evaluator.hpp"

namespace meshlm::cli {

std::function<int()> add_eval_command(CLI::App& app) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* sub = app.add_subcommand("eval", torch_command_description("eval"));
  sub->add_option("--checkpoint", o->checkpoint, "model .safetensors, checkpoint folder, or run folder (its newest checkpoint)")
      ->required();
  sub->add_option("--model-config", o->model_config, "model config, for weights without meshlm metadata");
  sub->add_option("--data", o->data, "prepared eval split (.h5)")->required();
  sub->add_option("--out", o->out, "report folder")->capture_default_str();
  sub->add_option("--limit", o->limit, "samples to generate (0: all)")->capture_default_str();
  sub->add_option("--samples", o->samples, "metric samples per mesh (the paper: 10000; 100000 for finer edges)")
      ->capture_default_str();
  sub->add_option("--faces-scale", o->faces_scale, "face-count condition: scale x ground-truth faces")->capture_default_str();
  sub->add_option("--points", o->points, "encoder points per sample (0: the run's train.points, else " + std::to_string(kDefaultEncoderPoints) + ")")
      ->capture_default_str();
  sub->add_option("--perplexity-batches", o->perplexity_batches, "teacher-forced batches for perplexity (0: all)")
      ->capture_default_str();
  sub->add_option("--report-samples", o->report_samples, "ground truth / generation pairs shown in report.html")
      ->capture_default_str();
  sub->add_option("--threads", o->threads, "threads (0: all cores)")->capture_default_str();
  sub->add_option("--condition-samples", o->condition_samples, "surface samples per mesh for condition accuracy")
      ->capture_default_str();
  add_sampling_flags(sub, &o->sampling, "sampling seed (sample i uses seed + i)");
  sub->add_flag("--quiet", [o](std::int64_t) { o->progress = false; }, "no line per sample");
  return [o] {
    const EvalSummary s = run_evaluation(*o);
    std::printf("evaluated %ld samples (%ld decode failures): CD %.3fe-2 (floor %.3fe-2)  ECD %.3fe-2  NC %.3f  "
                "condition accuracy %.3f  perplexity %.3f  exact %ld, first token wrong %ld\n",
                s.samples, s.decode_failures, s.cd * 100, s.floor_cd * 100, s.ecd * 100, s.nc, s.condition_accuracy,
                s.perplexity, s.exact, s.first_token_wrong);
    const std::filesystem::path out(o->out);
    std::printf("report: %s\n", (out / "report.html").string().c_str());
    std::printf("summary: %s, per sample: %s\n", (out / "summary.json").string().c_str(), (out / "samples.csv").string().c_str());
    return 0;
  };
}

}  // namespace meshlm::cli
