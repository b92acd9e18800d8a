// A MeshLM on disk: one safetensors file, official names, the model config
// as YAML in the metadata key "meshlm.model_config".
#pragma once

#include <string>

#include "model/mesh_lm.hpp"

namespace meshlm {

void save_model(MeshLMImpl& model, const std::string& path);

// `config_path` is needed only for files without meshlm's metadata (the
// official MeshAnything V2 checkpoint converted to safetensors).
MeshLM load_model(const std::string& path, const std::string& config_path = "");

}  // namespace meshlm
