// Chamfer distance between point sets (nanoflann k-d trees).
#pragma once

#include "data/mesh/point_index.hpp"

namespace meshlm {

// Mean nearest-neighbour L2 distance from a to b plus from b to a,
// unsquared, as MeshAnything V2's evaluation computes it.
double chamfer_distance(const Points3& a, const Points3& b);

// One direction of it: the mean distance from each point of `from` to its
// nearest neighbour in `to` (an index built once, queried from many sets).
double mean_nearest_distance(const Points3& from, const PointIndex& to);

}  // namespace meshlm
