// How connected a surface is, from its faces and vertex positions alone: the
// two symptoms of a triangle soup that CD does not show. A mesh whose faces
// share their edges has few boundary edges; a vertex that should have been
// shared but was written again a bin away is a near miss.
#pragma once

#include "data/mesh/mesh.hpp"

namespace meshlm {

// Edges used by exactly one face over all distinct edges (vertex pairs, either
// order); 0 for a closed surface, 1 for faces that share no edge. NaN without
// faces.
double boundary_edge_share(const Faces& faces);

// Share of vertices that have another vertex within `radius` (inclusive, so
// duplicates count); NaN without vertices. At radius 1/bins on a quantized
// mesh: a vertex an artist would have shared, placed one bin apart.
double near_vertex_share(const Vertices& vertices, double radius);

// near_vertex_share at one quantization bin (the frame's side over `bins`).
double near_miss_share(const Mesh& mesh, int bins);

}  // namespace meshlm
