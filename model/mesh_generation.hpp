// Point cloud -> mesh with a trained MeshLM, behind a torch-free interface
// (what `meshlm generate` and the evaluator call).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "data/mesh/mesh.hpp"
#include "data/mesh/point_cloud.hpp"
#include "model/model_config.hpp"
#include "model/sampling.hpp"

namespace meshlm {

class MeshLMImpl;  // model/mesh_lm.hpp: kept out of this header, which needs no torch

struct MeshGenerationResult {
  Generated generated;
  std::optional<QuantizedMesh> mesh;  // empty when the tokens do not decode
  std::string decode_error;
};

class MeshGenerator {
 public:
  // `weights`: a safetensors file, meshlm's (config in its metadata) or the
  // official checkpoint (then `config_path` names its model config).
  MeshGenerator(const std::string& weights, const std::string& config_path = "");
  ~MeshGenerator();
  MeshGenerator(const MeshGenerator&) = delete;
  MeshGenerator& operator=(const MeshGenerator&) = delete;

  const ModelConfig& config() const;
  // The loaded model, for callers that also score it (the evaluator's
  // perplexity) without loading the weights a second time.
  std::shared_ptr<MeshLMImpl> model() const;
  // `points` as sampled (any frame): normalized for the encoder here, then
  // its first `encoder_points` (0: all) fed, as training feeds a stored cloud
  // (encoder_points in point_cloud.hpp). `faces` < 0: no face-count condition.
  MeshGenerationResult generate(const PointCloud& points, int faces, const SamplingOptions& options,
                                int encoder_points = 0);
  // The same from what the encoder sees, as made by encoder_points or
  // encoder_input_from_mesh (surface_sampling.hpp).
  MeshGenerationResult generate_from_encoder_input(const PointCloud& encoder_input, int faces, const SamplingOptions& options);
  // Several at once, decoded as one batch (finished rows leave it). Input i
  // samples with seed options.seed + i, so results do not depend on how the
  // inputs are split into batches (up to rounding in the logits).
  // `references`: with model.reference, input i's reference mesh (quantized
  // as the model's meshes; tokenized here), required then and refused
  // otherwise.
  std::vector<MeshGenerationResult> generate_batch(const std::vector<PointCloud>& encoder_inputs, const std::vector<int>& faces,
                                                   const SamplingOptions& options,
                                                   const std::vector<QuantizedMesh>& references = {});
  // The weights packed as `options` asks (once per load; generate_batch does
  // it too), here on the calling thread's intra-op threads: callers that
  // decode on several threads at once pack first, before each has one.
  void pack_for(const SamplingOptions& options);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// Writes a freshly initialised model (seeded) for a config: a starting
// point for training, and for trying generate before any training.
void write_initialized_model(const std::string& config_path, const std::string& out, std::uint64_t seed);

}  // namespace meshlm
