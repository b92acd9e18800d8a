// Comparing meshes as sets of unordered triangles, for round-trip checks.
#pragma once

#include <array>
#include <vector>

#include "data/mesh/mesh.hpp"

namespace meshlm {

// Each face as its three vertex coordinates, the vertices in ascending order;
// the faces sorted. Two meshes with equal sets describe the same surface no
// matter how their vertices and faces are numbered or oriented.
std::vector<std::array<int, 9>> triangle_set(const QuantizedMesh& mesh);

// Each face as its three vertex coordinates in the face's own cyclic order,
// rotated to start at the smallest; the faces sorted. Equal sets mean the
// same faces, each the same way round.
std::vector<std::array<int, 9>> oriented_triangle_set(const QuantizedMesh& mesh);

// Same triangles and the same number of vertices.
bool same_triangles(const QuantizedMesh& a, const QuantizedMesh& b);

}  // namespace meshlm
