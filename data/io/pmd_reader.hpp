// 0 A.D.'s PMD models ("PSMD", versions 3 and 4), as the game's data
// packages ship them (art/meshes/*.dae.cached.pmd): positions and triangles;
// normals, texture coordinates, bone weights and props are skipped.
#pragma once

#include <string>

#include "data/mesh/mesh.hpp"

namespace meshlm {

// Throws Error naming the file for another magic or version, a size that
// does not match the counts, or a face index outside the vertices.
Mesh read_pmd(const std::string& path);

}  // namespace meshlm
