#include "model/mesh_generation.hpp"

#include "core/error.hpp"
#include "data/tokenizers/tokenizer.hpp"
#include "model/generator.hpp"
#include "model/model_file.hpp"

namespace meshlm {

struct MeshGenerator::State {
  MeshLM model{nullptr};
  std::unique_ptr<Tokenizer> tokenizer;
};

MeshGenerator::MeshGenerator(const std::string& weights, const std::string& config_path)
    : state_(std::make_unique<State>()) {
  state_->model = load_model(weights, config_path);
  TokenizerOptions topt;
  topt.bins = state_->model->config().bins;
  state_->tokenizer = make_tokenizer(state_->model->config().tokenizer, topt);
}

MeshGenerator::~MeshGenerator() = default;

const ModelConfig& MeshGenerator::config() const { return state_->model->config(); }

std::shared_ptr<MeshLMImpl> MeshGenerator::model() const { return state_->model.ptr(); }

MeshGenerationResult MeshGenerator::generate(const PointCloud& points, int faces, const SamplingOptions& options,
                                             int encoder_points) {
  return generate_from_encoder_input(meshlm::encoder_points(points, encoder_points), faces, options);
}

MeshGenerationResult MeshGenerator::generate_from_encoder_input(const PointCloud& normalized, int faces,
                                                                const SamplingOptions& options) {
  torch::NoGradGuard no_grad;
  const torch::Tensor input =
      torch::from_blob(const_cast<float*>(normalized.data()), {1, normalized.rows(), 6}, torch::kFloat32).clone();
  torch::Tensor face_ids;
  if (config().face_count_condition)
    face_ids = faces > 0 ? state_->model->face_count_ids({faces}, false) : torch::full({1}, config().max_faces, torch::kLong);
  const torch::Tensor prefix = state_->model->encode_prefix(input, face_ids);
  MeshGenerationResult result;
  result.generated = meshlm::generate(state_->model, *state_->tokenizer, prefix, options).front();
  try {
    result.mesh = state_->tokenizer->decode(result.generated.tokens);
  } catch (const DecodeError& e) {
    result.decode_error = e.what();
  }
  return result;
}

void write_initialized_model(const std::string& config_path, const std::string& out, std::uint64_t seed) {
  torch::manual_seed(seed);
  MeshLM model(ModelConfig::from_file(config_path));
  save_model(*model, out);
}

}  // namespace meshlm
