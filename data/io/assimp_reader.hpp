// Every other common asset format through Assimp (FBX, Collada, 3DS, AC3D,
// B3D, MD2/MD3/MD5, ASE, X, LWO, BLEND, MS3D, X3D, 3MF, ...): the whole scene
// merged with each node's transform applied, polygons triangulated, points
// and lines left out. meshlm's own readers keep OBJ and OFF (double
// precision), PLY and STL (OpenMesh) and glTF (tinygltf).
#pragma once

#include <string>
#include <vector>

#include "data/mesh/mesh.hpp"

namespace meshlm {

// Extensions (lower case, with the dot) this reader serves.
const std::vector<std::string>& assimp_extensions();

// Throws Error naming the file and Assimp's reason when it cannot be read
// or holds no triangles.
Mesh read_with_assimp(const std::string& path);

}  // namespace meshlm
