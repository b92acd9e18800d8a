// Marching cubes of a sampled field (OpenVDB's volumeToMesh): how predicted
// occupancy becomes a mesh to look at.
#pragma once

#include <vector>

#include "data/mesh/mesh.hpp"

namespace meshlm {

// `values`: n^3 samples at the points lo + (i, j, k) (hi - lo) / (n - 1),
// i slowest. Returns the surface where the field crosses `iso`, wound so
// that its normals point towards values below `iso` (outside, for an
// occupancy logit that is positive inside). Empty when the field does not
// cross `iso`.
Mesh iso_surface(const std::vector<float>& values, int n, double lo, double hi, double iso);

}  // namespace meshlm
