// meshlm generate: a point cloud (or a mesh to sample one from) -> a mesh.
// meshlm init-model: a freshly initialised model file for a config.
#include <cstdio>
#include <algorithm>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "apps/commands.hpp"
#include "apps/retrieval_fit_flags.hpp"
#include "apps/sampling_flags.hpp"
#include "apps/torch_commands.hpp"
#include "core/error.hpp"
#include "core/number_format.hpp"
#include "data/io/mesh_io.hpp"
#include "data/io/load_quantized.hpp"
#include "data/io/npy.hpp"
#include "data/mesh/quantize.hpp"
#include "data/mesh/surface_sampling.hpp"
#include "eval/evaluator.hpp"
#include "eval/retrieval.hpp"
#include "eval/shown_mesh.hpp"
#include "model/candidates.hpp"
#include "model/mesh_generation.hpp"

namespace meshlm::cli {
namespace {

struct GenerateOptions {
  std::string checkpoint, model_config, out = "out.obj";
  std::string retrieval;  // a training .h5: its nearest mesh is one more candidate (the hybrid)
  std::string retrieval_fit = "none";  // core/reference_pick.hpp
  double retrieval_fit_scale = StretchFitOptions{}.max_scale;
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
  warn_if_emulated_bf16(o.sampling);
  MESHLM_CHECK(o.points.empty() != o.meshes.empty(), "give exactly one of --points and --mesh (one or more files of that kind)");
  MESHLM_CHECK(o.batch > 0, "--batch must be positive (got " << o.batch << ")");
  const std::vector<std::string>& inputs = o.points.empty() ? o.meshes : o.points;
  const std::vector<std::string> outputs = output_paths(o, inputs);
  require_trained_decoder(o.checkpoint);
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
  std::unique_ptr<RetrievalIndex> retrieval;
  if (!o.retrieval.empty()) {
    RetrievalOptions ro;
    ro.seed = o.sampling.seed;
    retrieval = std::make_unique<RetrievalIndex>(o.retrieval, ro);
  }
  MESHLM_CHECK(is_retrieval_fit(o.retrieval_fit), "--retrieval-fit must be " << kRetrievalFits << ", got '" << o.retrieval_fit << "'");
  MESHLM_CHECK(o.retrieval_fit == "none" || retrieval,
               "--retrieval-fit " << o.retrieval_fit << " fits the retrieved mesh: give the training split with --retrieval TRAIN.h5");
  const ShowOptions show = show_options(o.retrieval_fit, o.retrieval_fit_scale, generator.config().bins, o.sampling.seed);
  // Each input's nearest training mesh, looked up (and fitted) once: the
  // hybrid's extra candidate, and for model.reference the mesh the input edits.
  std::vector<ShownMesh> retrieved;
  if (retrieval)
    for (const PointCloud& cloud : clouds) {
      const PointCloud in_frame = cloud_in_mesh_frame(cloud);
      retrieved.push_back(shown_mesh(*retrieval, retrieval->nearest_cloud(in_frame).index, in_frame, show));
    }
  std::vector<QuantizedMesh> references;
  if (generator.config().has_reference()) {
    MESHLM_CHECK(retrieval, o.checkpoint << " edits a reference (model.reference: nearest): give the training split with --retrieval TRAIN.h5");
    for (std::size_t i = 0; i < clouds.size(); ++i) {
      const ShownMesh& m = retrieved[i];
      MESHLM_CHECK(m.quantized.faces.rows() > 0, inputs[i] << ": the reference, training mesh '" << m.uid
                                                              << "', has no face left after cleaning at " << show.stretch.bins << " bins");
      references.push_back(m.quantized);
      std::printf("%s: reference: training mesh '%s'%s\n", inputs[i].c_str(), m.uid.c_str(),
                  m.fitted ? (", stretched by " + format_fixed(m.factors(0), 3) + " " + format_fixed(m.factors(1), 3) + " " +
                              format_fixed(m.factors(2), 3))
                                 .c_str()
                           : "");
    }
  }
  // Input i samples with seed + i (its candidate c with candidate_seed), whatever the batch size.
  const std::vector<CandidateSet> sets = generate_candidates(generator, clouds, std::vector<int>(clouds.size(), o.faces),
                                                             o.sampling, o.sampling.candidates, o.batch, references);
  std::string first_failure;
  long failures = 0;
  for (std::size_t i = 0; i < sets.size(); ++i) {
    const CandidateSet& set = sets[i];
    const std::string& in = inputs[i];
    for (std::size_t c = 0; c < set.candidates.size(); ++c) {
      const MeshGenerationResult& r = set.candidates[c];
      std::printf("%s: %sgenerated %zu tokens in %d steps (%s)", in.c_str(),
                  set.candidates.size() > 1 ? ("candidate " + std::to_string(c) + ": ").c_str() : "", r.generated.tokens.size(),
                  r.generated.steps, to_string(r.generated.status).c_str());
      if (set.candidates.size() > 1 || retrieval) std::printf(", score %s", format_fixed(set.scores[c] * 100, 3).c_str());
      std::printf("\n");
    }
    if (retrieval) {
      // The nearest training mesh, as the model would emit it, scored as one more candidate.
      const ShownMesh& m = retrieved[i];
      const double score = candidate_score(m.mesh, clouds[i], o.sampling.seed + i);
      const double best = set.chosen >= 0 ? set.scores[static_cast<std::size_t>(set.chosen)] : std::nan("");
      std::printf("%s: retrieved training mesh '%s'%s, score %s\n", in.c_str(), m.uid.c_str(), m.fitted ? " (stretched)" : "",
                  format_fixed(score * 100, 3).c_str());
      if (!(best <= score)) {
        write_mesh(outputs[i], m.mesh);
        std::printf("wrote %s: the retrieved training mesh '%s' (hybrid: it lies nearer the input than every candidate), "
                    "%ld vertices, %ld faces\n",
                    outputs[i].c_str(), m.uid.c_str(), static_cast<long>(m.mesh.vertices.rows()),
                    static_cast<long>(m.mesh.faces.rows()));
        continue;
      }
    }
    const MeshGenerationResult& r = set.best();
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
    write_mesh(outputs[i], dequantize(*r.mesh));
    std::printf("wrote %s: %s%ld vertices, %ld faces\n", outputs[i].c_str(),
                set.candidates.size() > 1 ? ("candidate " + std::to_string(set.chosen) + " of " +
                                             std::to_string(set.candidates.size()) + ", ").c_str()
                                          : "",
                static_cast<long>(r.mesh->vertices.rows()), static_cast<long>(r.mesh->faces.rows()));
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
  sub->add_option("--batch", o->batch, "decoder rows generated together (inputs, or inputs x candidates)")->capture_default_str();
  sub->add_option("--retrieval", o->retrieval,
                  "training split (.h5): its mesh nearest the input cloud is one more candidate; written when it scores best "
                  "(and, for a model.reference model, the mesh each input edits)");
  add_retrieval_fit_flags(sub, &o->retrieval_fit, &o->retrieval_fit_scale);
  add_sampling_flags(sub, &o->sampling, "sampling seed (input i uses seed + i, its candidate c seed + i + c * 2^24)");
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
  sub->add_option("--seed", *seed, "seed of the initial weights")->capture_default_str();
  return [config, out, seed] {
    write_initialized_model(*config, *out, *seed);
    std::printf("wrote %s\n", out->c_str());
    return 0;
  };
}

}  // namespace meshlm::cli
