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

// model.encoder.init: copies the point encoder's weights (point_encoder.*)
// from `path` (a model file, checkpoint folder or run folder) into `model`.
// Every encoder tensor of the model must be in the file with its shape; the
// file's others (the decoder, a geo_decoder the model lacks) are left.
// Throws naming the file and the first missing or mismatched tensor, before
// any weight is changed.
void load_encoder_weights(MeshLMImpl& model, const std::string& path);

// train.init: every weight from a meshlm model file (a run folder, a
// checkpoint folder or a model file) written for the same model: the same
// tokenizer and alphabet, and every tensor's shape. A fresh optimizer and
// schedule start from it (a fine-tuning), unlike --resume. A plain model
// may start a model.reference one: its position rows and the reference's
// segment embedding, which the plain model lacks, keep their initialisation.
// Throws naming the file and what differs, before any weight is changed.
void load_all_weights(MeshLMImpl& model, const std::string& path);

}  // namespace meshlm
