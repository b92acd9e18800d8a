// Cleaning a quantized mesh the way the reference does before tokenizing.
#pragma once

#include "data/mesh/mesh.hpp"

namespace meshlm {

// In this order: merge vertices with equal coordinates; drop faces with a
// repeated vertex or zero area (exact integer cross product); drop duplicate
// faces (same vertex set, the first kept); drop unreferenced vertices.
// Face order and the vertex order within each face are preserved, so the
// result is still in file order (what the `unsort` tokenizer needs).
QuantizedMesh clean(const QuantizedMesh& mesh);

// The same steps on float coordinates, before normalization (data
// preparation): only exactly coincident vertices merge, and a face is
// degenerate when its double-precision cross product is exactly zero.
Mesh clean(const Mesh& mesh);

}  // namespace meshlm
