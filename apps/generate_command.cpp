// meshlm generate: a point cloud (or a mesh to sample one from) -> a mesh.
// meshlm init-model: a freshly initialised model file for a config.
#include <cstdio>
#include <algorithm>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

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
  std::string checkpoint, model_config, out = "out.obj";
  std::vector<std::string> points, meshes;
  int faces = -1;
  int num_points = 0;  // 0: the run's train.points
  int batch = kDefaultEvalBatch;
  SamplingOptions sampling;
};

// Where input `path` is written: --out itself for one input, else
// --out/<input stem>.obj.
std::vector<std::string> output_paths(const GenerateOptions& o, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  if (inputs.size() == 1) {
    const std::string ext = fs::path(o.out).extension().string();
    MESHLM_CHECK(ext == ".obj" || ext == ".ply", o.out << ": the output must be .obj or .ply");
    return {o.out};
  }
  MESHLM_CHECK(fs::path(o.out).extension().empty(),
               o.out << ": with " << inputs.size() << " inputs, --out is a folder (one <input name>.obj each)");
  std::error_code ec;
  fs::create_directories(o.out, ec);
  MESHLM_CHECK(!ec, o.out << ": cannot create the output folder: " << ec.message());
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (const std::string& in : inputs) {
    const std::string stem = fs::path(in).stem().string();
    MESHLM_CHECK(seen.insert(stem).second, in << ": another input has the name '" << stem << "', so both would write "
                                                  << (fs::path(o.out) / (stem + ".obj")).string());
    out.push_back((fs::path(o.out) / (stem + ".obj")).string());
  }
  return out;
}

int run_generate(const GenerateOptions& o) {
  MESHLM_CHECK(o.points.empty() != o.meshes.empty(), "give exactly one of --points and --mesh (one or more files of that kind)");
  MESHLM_CHECK(o.batch > 0, "--batch must be positive (got " << o.batch << ")");
  const std::vector<std::string>& inputs = o.points.empty() ? o.meshes : o.points;
  const std::vector<std::string> outputs = output_paths(o, inputs);
  MeshGenerator generator(resolve_model_file(o.checkpoint), o.model_config);
  // The encoder sees as many points as in training, made from a mesh as the
  // run's dataset made them (its surface, count and seed for that file name).
  const int fed = o.num_points > 0 ? o.num_points : training_points(o.checkpoint, kDefaultEncoderPoints);
  std::vector<PointCloud> clouds;
  if (!o.points.empty()) {
    for (const std::string& p : o.points) clouds.push_back(encoder_points(read_npy_points(p), fed));
  } else {
    const TrainingSampling t = training_sampling(o.checkpoint);
    if (!t.note.empty()) std::fprintf(stderr, "note: %s\n", t.note.c_str());
    for (const std::string& m : o.meshes)
      clouds.push_back(encoder_input_from_mesh(load_mesh(m), std::filesystem::path(m).stem().string(), t.sampling, fed));
  }
  // Input i samples with seed + i, whatever the batch size.
  std::string first_failure;
  long failures = 0;
  for (std::size_t first = 0; first < clouds.size(); first += static_cast<std::size_t>(o.batch)) {
    const std::size_t n = std::min(clouds.size() - first, static_cast<std::size_t>(o.batch));
    const std::vector<PointCloud> batch(clouds.begin() + static_cast<long>(first), clouds.begin() + static_cast<long>(first + n));
    SamplingOptions sampling = o.sampling;
    sampling.seed += first;
    const std::vector<MeshGenerationResult> results = generator.generate_batch(batch, std::vector<int>(n, o.faces), sampling);
    for (std::size_t j = 0; j < n; ++j) {
      const MeshGenerationResult& r = results[j];
      const std::string& in = inputs[first + j];
      std::printf("%s: generated %zu tokens in %d steps (%s)\n", in.c_str(), r.generated.tokens.size(), r.generated.steps,
                  to_string(r.generated.status).c_str());
      std::string failure;
      if (!r.mesh)
        failure = "the generated tokens do not decode as " + generator.config().tokenizer + ": " + r.decode_error;
      else if (r.mesh->faces.rows() == 0)
        failure = "the generated mesh has no face left after cleaning";
      if (!failure.empty()) {
        std::fprintf(stderr, "%s: %s\n", in.c_str(), failure.c_str());
        if (failures++ == 0) first_failure = in + ": " + failure;
        continue;
      }
      write_mesh(outputs[first + j], dequantize(*r.mesh));
      std::printf("wrote %s: %ld vertices, %ld faces\n", outputs[first + j].c_str(), static_cast<long>(r.mesh->vertices.rows()),
                  static_cast<long>(r.mesh->faces.rows()));
    }
  }
  MESHLM_CHECK(failures == 0, (inputs.size() == 1 ? first_failure
                                                   : std::to_string(failures) + " of " + std::to_string(inputs.size()) +
                                                         " inputs gave no mesh (first: " + first_failure + ")"));
  return 0;
}

}  // namespace

std::function<int()> add_generate_command(CLI::App& app) {
  auto o = std::make_shared<GenerateOptions>();
  CLI::App* sub = app.add_subcommand("generate", torch_command_description("generate"));
  sub->add_option("--checkpoint", o->checkpoint, "a run folder (its newest checkpoint), a checkpoint folder or a model file")
      ->required();
  sub->add_option("--model-config", o->model_config, "model config, for weights without meshlm metadata");
  sub->add_option("--points", o->points, "point cloud .npy, P x 6 (xyz, normal); several: one batch");
  sub->add_option("--mesh", o->meshes, "mesh to sample the point cloud from; several: one batch");
  sub->add_option("--num-points", o->num_points, "points fed to the encoder (default: the run's train.points, else 4096)");
  sub->add_option("--faces", o->faces, "target face count (models trained with the face-count condition)");
  sub->add_option("--out", o->out, "output mesh (.obj or .ply); with several inputs a folder of <input name>.obj")
      ->capture_default_str();
  sub->add_option("--batch", o->batch, "inputs generated together in one decoder batch")->capture_default_str();
  add_sampling_flags(sub, &o->sampling, "sampling seed (input i uses seed + i)");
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
