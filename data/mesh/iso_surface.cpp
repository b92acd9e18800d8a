#include "data/mesh/iso_surface.hpp"

#include <openvdb/openvdb.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <mutex>

#include "core/error.hpp"
#include "data/mesh/vdb_polygons.hpp"

namespace meshlm {

Mesh iso_surface(const std::vector<float>& values, int n, double lo, double hi, double iso) {
  static std::once_flag init;
  std::call_once(init, [] { openvdb::initialize(); });
  MESHLM_CHECK(n >= 2 && values.size() == static_cast<std::size_t>(n) * n * n,
               "iso_surface: " << values.size() << " values for a grid of " << n << "^3");
  MESHLM_CHECK(hi > lo, "iso_surface: empty box");
  const double step = (hi - lo) / (n - 1);
  // OpenVDB's inside is below the iso-value: negate, so that the field's
  // high side (occupied) is inside. Points off the grid read as far outside.
  const float outside = static_cast<float>(-iso) + 1e3f;
  openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(outside);
  grid->setTransform(openvdb::math::Transform::createLinearTransform(step));
  auto acc = grid->getAccessor();
  std::size_t at = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) acc.setValue(openvdb::Coord(i, j, k), -values[at++]);
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> tris;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(*grid, points, tris, quads, -iso, 0.0);
  // The occupied side is below the iso-value after the negation: OpenVDB's
  // own winding points the normals outward.
  return mesh_from_vdb_polygons(points, tris, quads, [&](double world, int) { return lo + world; });
}

}  // namespace meshlm
