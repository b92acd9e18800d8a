#include "model/model_file.hpp"

#include <optional>
#include <utility>
#include <vector>

#include "core/checkpoint_folder.hpp"
#include "core/error.hpp"
#include "model/weights.hpp"

namespace meshlm {

namespace {
constexpr const char* kConfigKey = "meshlm.model_config";

// The model config a meshlm file carries; none in official weights.
std::optional<ModelConfig> stored_config(const SafetensorsFile& file, const std::string& path) {
  auto it = file.metadata.find(kConfigKey);
  if (it == file.metadata.end()) return std::nullopt;
  return ModelConfig::from_model_file_text(it->second, path + " [" + kConfigKey + "]");
}
}  // namespace

void save_model(MeshLMImpl& model, const std::string& path) {
  save_weights(model, path, {{"format", "pt"}, {kConfigKey, model.config().to_yaml()}});
}

MeshLM load_model(const std::string& path, const std::string& config_path) {
  const SafetensorsFile file = read_safetensors(path);
  ModelConfig config;
  if (!config_path.empty()) {
    config = ModelConfig::from_file(config_path);
  } else {
    std::optional<ModelConfig> stored = stored_config(file, path);
    MESHLM_CHECK(stored, path << ": no model config inside (not written by meshlm); pass its config with --model-config");
    config = *stored;
  }
  MeshLM model(config);
  // The official checkpoint has no face-count book: it stays initialised.
  load_weights(*model, file, path, {"face_count_embed."});
  model->eval();
  return model;
}

namespace {

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// The model file behind a setting's path, errors prefixed with the setting.
std::string model_file_of(const std::string& path, const char* key) {
  MESHLM_CHECK(!path.empty(), key << ": empty path");
  try {
    return resolve_model_file(path);
  } catch (const Error& e) {
    MESHLM_FAIL(key << ": " << e.what());
  }
  return "";  // not reached
}

}  // namespace

void load_encoder_weights(MeshLMImpl& model, const std::string& path) {
  const std::string file_path = model_file_of(path, "model.encoder.init");
  const SafetensorsFile file = read_safetensors(file_path);
  // Switches that change what the encoder computes without changing a
  // tensor's shape; official weights carry no config and are learned-query.
  if (const std::optional<ModelConfig> stored = stored_config(file, file_path)) {
    const EncoderConfig& source = stored->encoder;
    const EncoderConfig& run = model.config().encoder;
    MESHLM_CHECK(source.point_queries == run.point_queries && source.include_pi == run.include_pi,
                 "model.encoder.init: " << file_path << " was trained with encoder.point_queries " << source.point_queries
                                        << ", include_pi " << source.include_pi << "; this run has " << run.point_queries << ", "
                                        << run.include_pi << " (set them as the pretraining run had them)");
  }
  const std::string prefix = "point_encoder.";
  std::vector<std::pair<torch::Tensor, torch::Tensor>> copies;  // (target, source)
  for (const auto& [name, target] : module_tensors(*model.point_encoder)) {
    const std::string full = prefix + name;
    auto it = file.tensors.find(full);
    MESHLM_CHECK(it != file.tensors.end(), "model.encoder.init: " << file_path << ": tensor '" << full
                                                                  << "' is missing (an encoder of another config?)");
    MESHLM_CHECK(it->second.sizes() == target.sizes(), "model.encoder.init: " << file_path << ": tensor '" << full << "' has shape "
                                                                              << it->second.sizes() << ", the model expects "
                                                                              << target.sizes());
    copies.emplace_back(target, it->second);
  }
  torch::NoGradGuard no_grad;
  for (auto& [target, source] : copies) target.copy_(source.to(target.scalar_type()));
}

void load_all_weights(MeshLMImpl& model, const std::string& path) {
  const std::string file_path = model_file_of(path, "train.init");
  const SafetensorsFile file = read_safetensors(file_path);
  const std::optional<ModelConfig> stored = stored_config(file, file_path);
  MESHLM_CHECK(stored, "train.init: " << file_path << " has no meshlm model config (official weights: use model.encoder.init)");
  const ModelConfig& run = model.config();
  MESHLM_CHECK(stored->tokenizer == run.tokenizer && stored->bins == run.bins,
               "train.init: " << file_path << " was trained with tokenizer " << stored->tokenizer << " at " << stored->bins
                              << " bins; this run has " << run.tokenizer << " at " << run.bins);
  // A plain model may start a reference model (issue 41: the plain model
  // already generates; the fine-tuning teaches it to read a reference).
  const bool grows = run.has_reference() && !stored->has_reference();
  MESHLM_CHECK(grows || stored->has_reference() == run.has_reference(),
               "train.init: " << file_path << " was trained with model.reference " << stored->reference
                              << "; this run has " << run.reference << " (a reference model cannot start a plain one)");
  // Loaded into a copy first, so that a mismatch leaves the model as it was.
  MeshLM staging(grows ? *stored : run);
  load_weights(*staging, file, file_path);
  const auto source = module_tensors(*staging);
  std::vector<std::pair<torch::Tensor, torch::Tensor>> copies;  // (target rows, source)
  for (auto& [name, target] : module_tensors(model)) {
    auto it = source.find(name);
    if (it == source.end()) {
      // Only the reference's own segment embedding is new; it keeps its initialisation.
      MESHLM_CHECK(grows && name.rfind("reference_embed.", 0) == 0,
                   "train.init: " << file_path << " has no tensor '" << name << "'");
      continue;
    }
    const torch::Tensor& from = it->second;
    // The reference's positions come after the plain model's: its rows are
    // copied and the new ones keep their initialisation.
    const bool more_positions = grows && ends_with(name, ".embed_positions.weight") && from.dim() == 2 &&
                                target.dim() == 2 && from.size(0) < target.size(0) && from.size(1) == target.size(1);
    MESHLM_CHECK(more_positions || from.sizes() == target.sizes(), "train.init: " << file_path << ": tensor '" << name << "' has shape "
                                                                                  << from.sizes() << ", this run's is "
                                                                                  << target.sizes());
    copies.emplace_back(more_positions ? target.narrow(0, 0, from.size(0)) : target, from);
  }
  torch::NoGradGuard no_grad;
  for (auto& [target, from] : copies) target.copy_(from);
}

}  // namespace meshlm
