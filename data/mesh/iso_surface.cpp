#include "data/mesh/iso_surface.hpp"

#include <openvdb/openvdb.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <mutex>

#include "core/error.hpp"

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
  Mesh out;
  out.vertices.resize(static_cast<Eigen::Index>(points.size()), 3);
  for (std::size_t v = 0; v < points.size(); ++v)
    for (int c = 0; c < 3; ++c) out.vertices(static_cast<Eigen::Index>(v), c) = lo + points[v][c];
  out.faces.resize(static_cast<Eigen::Index>(tris.size() + 2 * quads.size()), 3);
  Eigen::Index f = 0;
  // OpenVDB winds its polygons opposite to the outward normal convention.
  for (const auto& t : tris) out.faces.row(f++) << t[0], t[2], t[1];
  for (const auto& q : quads) {
    out.faces.row(f++) << q[0], q[2], q[1];
    out.faces.row(f++) << q[0], q[3], q[2];
  }
  return out;
}

}  // namespace meshlm
