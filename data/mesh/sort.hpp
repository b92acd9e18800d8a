// The canonical vertex and face order of the sorted tokenizers.
#pragma once

#include <array>
#include <string>

#include "data/mesh/mesh.hpp"

namespace meshlm {

// Which stored coordinate is the primary, secondary and tertiary sort key.
// The reference's np.lexsort(vertices.T) sorts by c2, then c1, then c0.
using AxisOrder = std::array<int, 3>;
inline constexpr AxisOrder kReferenceAxisOrder{2, 1, 0};

// Parses "zyx"-style names (letters x, y, z, each once) into an AxisOrder.
AxisOrder parse_axis_order(const std::string& text);

// Vertices ascending by the axis order; each face's indices ascending; faces
// ascending lexicographically. Expects a cleaned mesh (no coincident vertices).
QuantizedMesh sort_mesh(const QuantizedMesh& mesh, const AxisOrder& axes = kReferenceAxisOrder);

}  // namespace meshlm
