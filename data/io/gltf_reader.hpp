// GLB / glTF scenes as one triangle mesh (tinygltf), node transforms applied,
// as trimesh's load(force='mesh') merges a scene.
#pragma once

#include <string>

#include "data/mesh/mesh.hpp"

namespace meshlm {

// Triangle primitives only (points and lines are skipped; strips and fans
// are expanded); throws Error naming the file for anything unreadable.
Mesh read_gltf(const std::string& path);

}  // namespace meshlm
