// meshlm eval: a checkpoint -> generations for an eval split -> metrics and a report.
// meshlm eval-occupancy: a pretrained encoder -> occupancy IoU and reconstructions.
#include <cstdio>
#include <filesystem>

#include "apps/commands.hpp"
#include "apps/renamed_flags.hpp"
#include "apps/retrieval_fit_flags.hpp"
#include "apps/sampling_flags.hpp"
#include "apps/torch_commands.hpp"
#include "data/mesh/point_cloud.hpp"
#include "eval/evaluator.hpp"
#include "eval/occupancy_eval.hpp"

namespace meshlm::cli {

std::function<int()> add_eval_command(CLI::App& app) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* sub = app.add_subcommand("eval", torch_command_description("eval"));
  sub->add_option("--checkpoint", o->checkpoint, "model .safetensors, checkpoint folder, or run folder (its newest checkpoint)")
      ->required();
  sub->add_option("--model-config", o->model_config, "model config, for weights without meshlm metadata");
  sub->add_option("--data", o->data, "prepared eval split (.h5)")->required();
  sub->add_option("--out", o->out, "report folder")->capture_default_str();
  sub->add_option("--retrieval", o->retrieval,
                  "training split (.h5): the retrieval baseline beside the generations, and each generation's nearest training mesh");
  sub->add_option("--reference", o->reference,
                  "model.reference: nearest (retrieval's pick), random (a seeded random training mesh) or self (the shape's own "
                  "training record: training shapes only) as each shape's reference")
      ->capture_default_str();
  add_retrieval_fit_flags(sub, &o->retrieval_fit, &o->retrieval_fit_scale);
  sub->add_option("--limit", o->limit, "samples to generate (0: all)")->capture_default_str();
  sub->add_option("--samples", o->samples, "metric samples per mesh (the paper: 10000; 100000 for finer edges)")
      ->capture_default_str();
  sub->add_option("--faces-scale", o->faces_scale, "face-count condition: scale x ground-truth faces")->capture_default_str();
  sub->add_option(flag_names("eval", "--num-points"), o->points, "encoder points per sample (0: the run's train.points, else " + std::to_string(kDefaultEncoderPoints) + ")")
      ->capture_default_str();
  sub->add_option("--perplexity-batches", o->perplexity_batches, "teacher-forced batches for perplexity (0: all)")
      ->capture_default_str();
  sub->add_option("--report-samples", o->report_samples, "ground truth / generation pairs shown in report.html")
      ->capture_default_str();
  sub->add_option("--threads", o->threads, "threads (0: all cores)")->capture_default_str();
  sub->add_option("--batch", o->batch, "decoder rows generated together (samples, or samples x candidates)")->capture_default_str();
  sub->add_option("--condition-samples", o->condition_samples, "surface samples per mesh for condition accuracy")
      ->capture_default_str();
  add_sampling_flags(sub, &o->sampling, "sampling seed (sample i uses seed + i, its candidate c seed + i + c * 2^24)");
  sub->add_flag("--quiet", [o](std::int64_t) { o->progress = false; }, "no line per sample");
  return [o] {
    warn_if_emulated_bf16(o->sampling);
    const EvalSummary s = run_evaluation(*o);
    std::printf("evaluated %ld samples (%ld decode failures): CD %.3fe-2 (floor %.3fe-2)  ECD %.3fe-2  NC %.3f  "
                "condition accuracy %.3f  perplexity %.3f  exact %ld, first token wrong %ld\n",
                s.samples, s.decode_failures, s.cd * 100, s.floor_cd * 100, s.ecd * 100, s.nc, s.condition_accuracy,
                s.perplexity, s.exact, s.first_token_wrong);
    if (s.has_retrieval)
      std::printf("retrieval baseline: CD %.3fe-2  ECD %.3fe-2  NC %.3f; generations' nearest training mesh: CD %.3fe-2 "
                  "(a copy of it: %.3fe-2)\n",
                  s.retrieval_cd * 100, s.retrieval_ecd * 100, s.retrieval_nc, s.nearest_train_cd * 100,
                  s.nearest_train_floor * 100);
    if (s.has_reference)
      std::printf("references (%s): generations lie %.3fe-2 from theirs, a copy %.3fe-2 (per shape %.2fx the copy floor)\n",
                  s.reference_pick.c_str(), s.reference_cd * 100, s.reference_floor * 100, s.reference_ratio);
    const std::filesystem::path out(o->out);
    std::printf("report: %s\n", (out / "report.html").string().c_str());
    std::printf("summary: %s, per sample: %s\n", (out / "summary.json").string().c_str(), (out / "samples.csv").string().c_str());
    return 0;
  };
}

std::function<int()> add_eval_occupancy_command(CLI::App& app) {
  auto o = std::make_shared<OccupancyEvalOptions>();
  CLI::App* sub = app.add_subcommand("eval-occupancy", torch_command_description("eval-occupancy"));
  sub->add_option("--checkpoint", o->checkpoint, "pretraining run folder, checkpoint folder or model file")->required();
  sub->add_option("--data", o->data, "prepared split with occupancy samples (.h5)")->required();
  sub->add_option("--out", o->out, "report folder")->capture_default_str();
  sub->add_option(flag_names("eval-occupancy", "--num-points"), o->points, "encoder points per shape (0: the run's train.points)")->capture_default_str();
  sub->add_option("--limit", o->limit, "shapes scored (0: all)")->capture_default_str();
  sub->add_option("--grid", o->grid, "reconstruction grid per axis")->capture_default_str();
  sub->add_option("--report-samples", o->report_samples, "reconstructions shown in report.html")->capture_default_str();
  sub->add_option("--threads", o->threads, "threads (0: all cores)")->capture_default_str();
  return [o] {
    const OccupancyEvalSummary s = run_occupancy_evaluation(*o);
    std::printf("scored %ld shapes: IoU %.3f [%.3f, %.3f] (uniform queries %.3f), accuracy %.3f\n", s.shapes, s.iou.mean,
                s.iou.lo, s.iou.hi, s.iou_volume.mean, s.accuracy);
    std::printf("report: %s\n", (std::filesystem::path(o->out) / "report.html").string().c_str());
    return 0;
  };
}

}  // namespace meshlm::cli
