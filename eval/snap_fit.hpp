// A retrieved mesh's vertices moved onto the input cloud (issue 41): after
// the stretch (eval/stretch_fit.hpp), the lookup still lies about 6x the
// sampling floor from its shape, and much of that is vertices off the
// shape's surface. Moving each vertex that lies far from the cloud to its
// nearest cloud point keeps the faces and brings the surface onto the
// cloud (docs/results/reference.md, "The edit that would help"). Sees the
// input cloud only, never the truth.
#pragma once

#include "data/mesh/mesh.hpp"
#include "data/mesh/point_cloud.hpp"

namespace meshlm {

struct SnapFitOptions {
  // A vertex farther than this from every cloud point (the [-0.5, 0.5]
  // frame; a bin is 1/128) moves to the nearest one. 0.01 was the best of
  // 0.01, 0.02 and 0.04 in the check that proposed it.
  double max_distance = 0.01;
};

// `mesh` (in the frame of `cloud`, a stored cloud) with each vertex farther
// than max_distance from the cloud moved onto its nearest cloud point. The
// faces are kept as they are; quantizing may then merge vertices.
Mesh snap_to_cloud(const Mesh& mesh, const PointCloud& cloud, const SnapFitOptions& options);

}  // namespace meshlm
