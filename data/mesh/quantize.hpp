// Normalizing a float mesh into the unit box and quantizing it to integer bins.
#pragma once

#include "data/mesh/mesh.hpp"

namespace meshlm {

// Centres the bounding box of the referenced vertices at the origin, divides
// by its longest extent and clips to [-0.5, 0.5], with the reference's
// operation order so that boundary cases round the same way.
Mesh normalize_to_unit_box(const Mesh& mesh);

// q = clip(round_half_even((v + 0.5) * bins - 0.5), 0, bins - 1) per coordinate.
// Faces are copied unchanged; no cleaning happens here.
QuantizedMesh quantize(const Mesh& normalized, int bins);

// The reference's inverse: q / bins - 0.5, so coordinates lie in [-0.5, 0.5).
Mesh dequantize(const QuantizedMesh& mesh);

}  // namespace meshlm
