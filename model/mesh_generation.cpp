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
  state_->tokenizer = make_tokenizer(state_->model->config().tokenizer, state_->model->config().tokenizer_options());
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
  return generate_batch({normalized}, {faces}, options).front();
}

std::vector<MeshGenerationResult> MeshGenerator::generate_batch(const std::vector<PointCloud>& inputs,
                                                                const std::vector<int>& faces, const SamplingOptions& options) {
  MESHLM_CHECK(inputs.size() == faces.size(), "generate_batch: " << inputs.size() << " inputs, " << faces.size() << " face counts");
  if (inputs.empty()) return {};
  torch::NoGradGuard no_grad;
  // Each prefix encoded on its own: the same numbers as one at a time, and
  // clouds of different sizes need no padding.
  std::vector<torch::Tensor> prefixes;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const PointCloud& cloud = inputs[i];
    const torch::Tensor input =
        torch::from_blob(const_cast<float*>(cloud.data()), {1, cloud.rows(), 6}, torch::kFloat32).clone();
    torch::Tensor face_ids;
    if (config().face_count_condition)
      face_ids = faces[i] > 0 ? state_->model->face_count_ids({faces[i]}, false)
                              : torch::full({1}, config().max_faces, torch::kLong);
    prefixes.push_back(state_->model->encode_prefix(input, face_ids));
  }
  const std::vector<Generated> generated =
      meshlm::generate(state_->model, *state_->tokenizer, torch::cat(prefixes, 0), options);
  std::vector<MeshGenerationResult> results(inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    results[i].generated = generated[i];
    try {
      results[i].mesh = state_->tokenizer->decode(generated[i].tokens);
    } catch (const DecodeError& e) {
      results[i].decode_error = e.what();
    }
  }
  return results;
}

void write_initialized_model(const std::string& config_path, const std::string& out, std::uint64_t seed) {
  torch::manual_seed(seed);
  MeshLM model(ModelConfig::from_file(config_path));
  save_model(*model, out);
}

}  // namespace meshlm
