#include "model/mesh_generation.hpp"

#include <map>
#include <mutex>

#include "core/error.hpp"
#include "data/tokenizers/tokenizer.hpp"
#include "model/generator.hpp"
#include "model/model_file.hpp"

namespace meshlm {

struct MeshGenerator::State {
  MeshLM model{nullptr};
  std::unique_ptr<Tokenizer> tokenizer;
  // The loaded weights never change: packed at the first generation that
  // asks for them, for every later one of the same products (declared after
  // the model: dropped first).
  std::unique_ptr<PackedWeightsScope> packed;
  std::unique_ptr<PackedEncoderScope> packed_encoder;  // with bfloat16 weights only
  torch::ScalarType packed_type = torch::kFloat32;
  std::mutex packing;  // generate_batch may run on several threads at once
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

void MeshGenerator::pack_for(const SamplingOptions& options) {
  torch::NoGradGuard no_grad;
  // Concurrent calls share the options (generate_candidates' batches), so
  // only the first packs; none drops what another is using.
  std::lock_guard<std::mutex> lock(state_->packing);
  const bool bfloat16_weights = packed_bfloat16(options);
  const torch::ScalarType type = bfloat16_weights ? torch::kBFloat16 : torch::kFloat32;
  if (!options.packed_weights || (options.bfloat16 && !bfloat16_weights)) {
    state_->packed.reset();  // ATen's products asked for
    state_->packed_encoder.reset();
  } else if (!state_->packed || state_->packed_type != type) {
    state_->packed.reset();
    state_->packed_encoder.reset();
    state_->packed = std::make_unique<PackedWeightsScope>(*state_->model->transformer, true, type);
    // The encoder's float32 products need no packed copy (rows_linear);
    // its bfloat16 ones read one, packed once per load like the decoder's.
    if (bfloat16_weights)
      state_->packed_encoder = std::make_unique<PackedEncoderScope>(*state_->model->point_encoder->shape(), type);
    state_->packed_type = type;
  }
}

std::vector<MeshGenerationResult> MeshGenerator::generate_batch(const std::vector<PointCloud>& inputs,
                                                                const std::vector<int>& faces, const SamplingOptions& options,
                                                                const std::vector<QuantizedMesh>& references) {
  MESHLM_CHECK(inputs.size() == faces.size(), "generate_batch: " << inputs.size() << " inputs, " << faces.size() << " face counts");
  MESHLM_CHECK(config().has_reference() ? references.size() == inputs.size() : references.empty(),
               (config().has_reference() ? "this model (model.reference: nearest) needs a reference mesh per input (--retrieval TRAIN.h5), got "
                                         : "reference meshes for a model without model.reference: ")
                   << references.size() << " for " << inputs.size() << " inputs");
  if (inputs.empty()) return {};
  torch::NoGradGuard no_grad;
  pack_for(options);
  // Each prefix encoded on its own: the same numbers as one at a time, and
  // clouds of different sizes need no padding. An input equal to an earlier
  // one (a shape's candidates) takes that one's encoding.
  std::vector<torch::Tensor> prefixes, encoded;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const PointCloud& cloud = inputs[i];
    std::size_t same = 0;
    while (same < i && !(faces[same] == faces[i] && inputs[same].rows() == cloud.rows() && inputs[same] == cloud)) ++same;
    if (same < i) {
      encoded.push_back(encoded[same]);
    } else {
      const torch::Tensor input =
          torch::from_blob(const_cast<float*>(cloud.data()), {1, cloud.rows(), 6}, torch::kFloat32).clone();
      torch::Tensor face_ids;
      if (config().face_count_condition)
        face_ids = faces[i] > 0 ? state_->model->face_count_ids({faces[i]}, false)
                                : torch::full({1}, config().max_faces, torch::kLong);
      encoded.push_back(state_->model->encode_prefix(input, face_ids));
    }
    torch::Tensor prefix = encoded.back();
    if (!references.empty()) {
      Encoded reference;
      try {
        reference = state_->tokenizer->encode(references[i]);
      } catch (const Error& e) {
        MESHLM_FAIL("the reference mesh of input " << i << " cannot be tokenized: " << e.what());
      }
      prefix = state_->model->reference_prefix(prefix, reference);
    }
    prefixes.push_back(prefix);
  }
  // Rows whose prefixes (references) are equally long decode as one batch;
  // each row keeps the seed it would have had in a single batch.
  std::map<int64_t, std::vector<std::size_t>> by_length;
  for (std::size_t i = 0; i < inputs.size(); ++i) by_length[prefixes[i].size(1)].push_back(i);
  std::vector<Generated> generated(inputs.size());
  for (const auto& [length, rows] : by_length) {
    SamplingOptions group = options;
    group.row_seeds.clear();
    std::vector<torch::Tensor> batch;
    for (std::size_t i : rows) {
      batch.push_back(prefixes[i]);
      group.row_seeds.push_back(options.row_seeds.empty() ? options.seed + i : options.row_seeds[i]);
    }
    const std::vector<Generated> out = meshlm::generate(state_->model, *state_->tokenizer, torch::cat(batch, 0), group);
    for (std::size_t j = 0; j < rows.size(); ++j) generated[rows[j]] = out[j];
  }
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
