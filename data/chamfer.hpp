// Chamfer distance between point sets (nanoflann k-d trees).
#pragma once

#include <Eigen/Core>

namespace meshlm {

using Points3 = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;

// Mean nearest-neighbour L2 distance from a to b plus from b to a,
// unsquared, as MeshAnything V2's evaluation computes it.
double chamfer_distance(const Points3& a, const Points3& b);

}  // namespace meshlm
