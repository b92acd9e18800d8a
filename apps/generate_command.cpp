// meshlm generate: a point cloud (or a mesh to sample one from) -> a mesh.
// meshlm init-model: a freshly initialised model file for a config.
#include <cstdio>
#include <filesystem>

#include "apps/commands.hpp"
#include "apps/sampling_flags.hpp"
#include "apps/torch_commands.hpp"
#include "core/error.hpp"
#include "data/io/mesh_io.hpp"
#include "data/io/npy.hpp"
#include "data/mesh/quantize.hpp"
#include "data/mesh/surface_sampling.hpp"
#include "eval/evaluator.hpp"
#include "model/mesh_generation.hpp"

namespace meshlm::cli {
namespace {

struct GenerateOptions {
  std::string checkpoint, model_config, points, mesh, out = "out.obj";
  int faces = -1;
  int num_points = 0;  // 0: the run's train.points
  SamplingOptions sampling;
};

int run_generate(const GenerateOptions& o) {
  MESHLM_CHECK(o.points.empty() != o.mesh.empty(), "give exactly one of --points and --mesh");
  const std::string ext = std::filesystem::path(o.out).extension().string();
  MESHLM_CHECK(ext == ".obj" || ext == ".ply", o.out << ": the output must be .obj or .ply");
  MeshGenerator generator(resolve_model_file(o.checkpoint), o.model_config);
  // The encoder sees as many points as in training, made from a mesh as the
  // run's dataset made them (its surface, count and seed for that file name).
  const int fed = o.num_points > 0 ? o.num_points : training_points(o.checkpoint, kDefaultEncoderPoints);
  PointCloud points;
  if (!o.points.empty()) {
    points = encoder_points(read_npy_points(o.points), fed);
  } else {
    const TrainingSampling t = training_sampling(o.checkpoint);
    if (!t.note.empty()) std::fprintf(stderr, "note: %s\n", t.note.c_str());
    points = encoder_input_from_mesh(load_mesh(o.mesh), std::filesystem::path(o.mesh).stem().string(), t.sampling, fed);
  }
  const MeshGenerationResult r = generator.generate_from_encoder_input(points, o.faces, o.sampling);
  std::printf("generated %zu tokens in %d steps (%s)\n", r.generated.tokens.size(), r.generated.steps,
              to_string(r.generated.status).c_str());
  MESHLM_CHECK(r.mesh.has_value(), "the generated tokens do not decode as " << generator.config().tokenizer << ": "
                                                                             << r.decode_error);
  MESHLM_CHECK(r.mesh->faces.rows() > 0, "the generated mesh has no face left after cleaning");
  write_mesh(o.out, dequantize(*r.mesh));
  std::printf("wrote %s: %ld vertices, %ld faces\n", o.out.c_str(), static_cast<long>(r.mesh->vertices.rows()),
              static_cast<long>(r.mesh->faces.rows()));
  return 0;
}

}  // namespace

std::function<int()> add_generate_command(CLI::App& app) {
  auto o = std::make_shared<GenerateOptions>();
  CLI::App* sub = app.add_subcommand("generate", torch_command_description("generate"));
  sub->add_option("--checkpoint", o->checkpoint, "a run folder (its newest checkpoint), a checkpoint folder or a model file")
      ->required();
  sub->add_option("--model-config", o->model_config, "model config, for weights without meshlm metadata");
  sub->add_option("--points", o->points, "point cloud .npy, P x 6 (xyz, normal)");
  sub->add_option("--mesh", o->mesh, "mesh to sample the point cloud from");
  sub->add_option("--num-points", o->num_points, "points fed to the encoder (default: the run's train.points, else 4096)");
  sub->add_option("--faces", o->faces, "target face count (models trained with the face-count condition)");
  sub->add_option("--out", o->out, "output mesh (.obj or .ply)")->capture_default_str();
  add_sampling_flags(sub, &o->sampling, "sampling seed");
  sub->add_flag("!--no-mask", o->sampling.use_grammar, "do not mask tokens the grammar forbids");
  return [o] { return run_generate(*o); };
}

std::function<int()> add_init_model_command(CLI::App& app) {
  auto config = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto seed = std::make_shared<std::uint64_t>(0);
  CLI::App* sub = app.add_subcommand("init-model", torch_command_description("init-model"));
  sub->add_option("--config", *config, "model config (configs/model/*.yaml)")->required();
  sub->add_option("--out", *out, "output .safetensors")->required();
  sub->add_option("--seed", *seed)->capture_default_str();
  return [config, out, seed] {
    write_initialized_model(*config, *out, *seed);
    std::printf("wrote %s\n", out->c_str());
    return 0;
  };
}

}  // namespace meshlm::cli
