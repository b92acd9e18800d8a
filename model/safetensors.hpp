// The safetensors format: 8-byte little-endian header size, a JSON header
// {name: {dtype, shape, data_offsets: [begin, end]}, "__metadata__": {...}},
// then the raw little-endian tensor bytes (offsets relative to their start).
#pragma once

#include <torch/torch.h>

#include <map>
#include <string>

namespace meshlm {

struct SafetensorsFile {
  std::map<std::string, torch::Tensor> tensors;
  std::map<std::string, std::string> metadata;
};

// Throws Error naming the file and the tensor for a bad header, offsets
// outside the file, an unknown dtype or a size that does not match the shape.
SafetensorsFile read_safetensors(const std::string& path);

// Writes through a temporary file that is fsynced and renamed into place.
void write_safetensors(const std::string& path, const std::map<std::string, torch::Tensor>& tensors,
                       const std::map<std::string, std::string>& metadata = {});

}  // namespace meshlm
