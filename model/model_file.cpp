#include "model/model_file.hpp"

#include "core/error.hpp"
#include "model/weights.hpp"

namespace meshlm {

namespace {
constexpr const char* kConfigKey = "meshlm.model_config";
}

void save_model(MeshLMImpl& model, const std::string& path) {
  save_weights(model, path, {{"format", "pt"}, {kConfigKey, model.config().to_yaml()}});
}

MeshLM load_model(const std::string& path, const std::string& config_path) {
  const SafetensorsFile file = read_safetensors(path);
  ModelConfig config;
  if (!config_path.empty()) {
    config = ModelConfig::from_file(config_path);
  } else {
    auto it = file.metadata.find(kConfigKey);
    MESHLM_CHECK(it != file.metadata.end(),
                 path << ": no model config inside (not written by meshlm); pass its config with --model-config");
    config = ModelConfig::from_yaml_text(it->second, path + " [" + kConfigKey + "]");
  }
  MeshLM model(config);
  // The official checkpoint has no face-count book: it stays initialised.
  load_weights(*model, file, path, {"face_count_embed."});
  model->eval();
  return model;
}

}  // namespace meshlm
