// OpenVDB's volumeToMesh output as a Mesh: the watertight surface and the
// occupancy reconstruction both go through it. Internal to data/mesh (the
// only place that includes OpenVDB).
#pragma once

#include <openvdb/openvdb.h>

#include <vector>

#include "data/mesh/mesh.hpp"

namespace meshlm {

// `to_frame(world, c)`: coordinate c of a world-space point in the caller's
// frame. Quads become two triangles. OpenVDB winds its polygons with the
// normals pointing out of the region below the iso-value (measured: a
// ball's field gives a positive signed volume), which is kept.
template <typename ToFrame>
Mesh mesh_from_vdb_polygons(const std::vector<openvdb::Vec3s>& points, const std::vector<openvdb::Vec3I>& tris,
                            const std::vector<openvdb::Vec4I>& quads, ToFrame&& to_frame) {
  Mesh out;
  out.vertices.resize(static_cast<Eigen::Index>(points.size()), 3);
  for (std::size_t i = 0; i < points.size(); ++i)
    for (int c = 0; c < 3; ++c) out.vertices(static_cast<Eigen::Index>(i), c) = to_frame(points[i][c], c);
  out.faces.resize(static_cast<Eigen::Index>(tris.size() + 2 * quads.size()), 3);
  Eigen::Index f = 0;
  for (const auto& t : tris) out.faces.row(f++) << t[0], t[1], t[2];
  for (const auto& q : quads) {
    out.faces.row(f++) << q[0], q[1], q[2];
    out.faces.row(f++) << q[0], q[2], q[3];
  }
  return out;
}

}  // namespace meshlm
