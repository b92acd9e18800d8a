// What the generation tests decode with: a random-weight model, its
// tokenizer and a batch of prefixes.
#pragma once

#include <memory>

#include "model/mesh_lm.hpp"

namespace meshlm::test {

struct GenerationSetup {
  MeshLM model{nullptr};
  std::unique_ptr<Tokenizer> tokenizer;
  torch::Tensor prefix;
};

}  // namespace meshlm::test
