// Cleaning a quantized mesh the way the reference does before tokenizing.
#pragma once

#include "data/mesh.hpp"

namespace meshlm {

// In this order: merge vertices with equal coordinates; drop faces with a
// repeated vertex or zero area (exact integer cross product); drop duplicate
// faces (same vertex set, the first kept); drop unreferenced vertices.
// Face order and the vertex order within each face are preserved, so the
// result is still in file order (what the `unsort` tokenizer needs).
QuantizedMesh clean(const QuantizedMesh& mesh);

}  // namespace meshlm
