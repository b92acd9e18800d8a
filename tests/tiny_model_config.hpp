// The small model shapes the model tests share (shapes of the golden files).
#pragma once

#include <string>

#include "model/model_config.hpp"

namespace meshlm::test {

inline ModelConfig tiny_model_config(const std::string& tokenizer, int bins, int max_faces, bool pre_ln = true) {
  ModelConfig c;
  c.tokenizer = tokenizer;
  c.bins = bins;
  c.max_faces = max_faces;
  c.decoder = DecoderConfig{2, 32, 4, 64, pre_ln, 0.0, 0.0};
  c.encoder.width = 32;
  c.encoder.heads = 4;
  c.encoder.num_latents = 8;
  c.encoder.encoder_layers = 1;
  c.encoder.decoder_layers = 1;
  c.encoder.embed_dim = 8;
  return c;
}

}  // namespace meshlm::test
