// Module weights <-> safetensors, under the official MeshAnything V2 names
// (meshlm's modules are named like the checkpoint, so the map is identity
// apart from the parts one side has and the other does not).
#pragma once

#include <torch/torch.h>

#include <map>
#include <string>
#include <vector>

#include "model/safetensors.hpp"

namespace meshlm {

struct WeightLoadReport {
  std::vector<std::string> missing;  // module tensors the file lacks (kept as initialised)
  std::vector<std::string> ignored;  // file tensors meshlm does not use (geo_decoder, shape_projection, ...)
};

std::map<std::string, torch::Tensor> module_tensors(const torch::nn::Module& module);

void save_weights(const torch::nn::Module& module, const std::string& path,
                  const std::map<std::string, std::string>& metadata = {});

// Copies every tensor of `file` into `module`, converting dtypes. Throws
// Error for a shape mismatch, for a tensor the module does not know (unless
// it belongs to the parts of the official checkpoint meshlm does not build),
// and for missing tensors unless their names start with one of `may_miss`.
WeightLoadReport load_weights(torch::nn::Module& module, const SafetensorsFile& file, const std::string& source,
                              const std::vector<std::string>& may_miss = {});

}  // namespace meshlm
