// The asset-to-token-ready path: load, normalize, quantize, clean.
#pragma once

#include <string>

#include "data/mesh/mesh.hpp"

namespace meshlm {

// Throws Error naming the file when it cannot be read or nothing is left
// after cleaning. The result is in file order; tokenizers sort as they need.
QuantizedMesh load_quantized(const std::string& path, int bins);

// The same steps for a mesh already in memory (`source` names it in errors).
QuantizedMesh quantize_and_clean(const Mesh& mesh, int bins, const std::string& source);

}  // namespace meshlm
