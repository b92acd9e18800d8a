// The watertight surface of the reference's export_to_watertight: an
// unsigned distance field on an N^3 grid over the mesh scaled into
// [-0.95, 0.95], its iso-surface at distance 2/N, mapped back. OpenVDB does
// both steps (meshToUnsignedDistanceField, volumeToMesh).
#pragma once

#include "data/mesh/mesh.hpp"

namespace meshlm {

// `resolution` = N (the reference's 2^octree_depth, 128 by default).
Mesh watertight_surface(const Mesh& mesh, int resolution);

}  // namespace meshlm
