// Merging coincident vertices and dropping unreferenced ones, for float meshes.
#pragma once

#include "data/mesh/mesh.hpp"

namespace meshlm {

// Merges vertices whose coordinates agree after rounding v * 10^digits to the
// nearest integer (half to even, as numpy does); the first vertex of a group
// keeps its coordinates. Faces are remapped, vertex order is first-seen order.
Mesh merge_close_vertices(const Mesh& mesh, int digits = 8);

// Drops vertices that no face references, keeping the order of the rest.
Mesh drop_unreferenced_vertices(const Mesh& mesh);

}  // namespace meshlm
