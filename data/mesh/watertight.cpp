#include "data/mesh/watertight.hpp"

#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <mutex>
#include <vector>

#include "core/error.hpp"

namespace meshlm {

Mesh watertight_surface(const Mesh& mesh, int resolution) {
  static std::once_flag init;
  std::call_once(init, [] { openvdb::initialize(); });
  MESHLM_CHECK(resolution >= 8, "watertight resolution must be at least 8, got " << resolution);
  MESHLM_CHECK(mesh.faces.rows() > 0, "watertight_surface: mesh has no faces");
  const Eigen::RowVector3d lo = mesh.vertices.colwise().minCoeff(), hi = mesh.vertices.colwise().maxCoeff();
  const Eigen::RowVector3d centre = (lo + hi) * 0.5;
  const double extent = (hi - lo).maxCoeff();
  MESHLM_CHECK(extent > 0, "watertight_surface: mesh has no extent");
  const double scale = 2.0 * 0.95 / extent;  // into [-0.95, 0.95]
  const double voxel = 2.0 / resolution;      // the grid spans [-1, 1]

  // World space shifted by +1, so that grid point i sits at -1 + i * voxel
  // in the scaled frame, as mesh2sdf's grid.
  std::vector<openvdb::Vec3s> points(mesh.vertices.rows());
  for (Eigen::Index i = 0; i < mesh.vertices.rows(); ++i) {
    const Eigen::RowVector3d p = (mesh.vertices.row(i) - centre) * scale;
    points[i] = openvdb::Vec3s(static_cast<float>(p(0) + 1), static_cast<float>(p(1) + 1), static_cast<float>(p(2) + 1));
  }
  std::vector<openvdb::Vec3I> triangles(mesh.faces.rows());
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f)
    triangles[f] = openvdb::Vec3I(mesh.faces(f, 0), mesh.faces(f, 1), mesh.faces(f, 2));
  std::vector<openvdb::Vec4I> quads;

  const openvdb::math::Transform::Ptr xform = openvdb::math::Transform::createLinearTransform(voxel);
  // A band of 3 voxels holds the iso-value of one voxel with room to spare.
  const openvdb::FloatGrid::Ptr udf =
      openvdb::tools::meshToUnsignedDistanceField<openvdb::FloatGrid>(*xform, points, triangles, quads, 3.0f);
  std::vector<openvdb::Vec3s> out_points;
  std::vector<openvdb::Vec3I> out_tris;
  std::vector<openvdb::Vec4I> out_quads;
  openvdb::tools::volumeToMesh(*udf, out_points, out_tris, out_quads, 2.0 / resolution, 0.0);

  Mesh out;
  out.vertices.resize(static_cast<Eigen::Index>(out_points.size()), 3);
  for (std::size_t i = 0; i < out_points.size(); ++i) {
    // volumeToMesh returns world coordinates; back to the input frame.
    for (int c = 0; c < 3; ++c) out.vertices(i, c) = (out_points[i][c] - 1.0) / scale + centre(c);
  }
  out.faces.resize(static_cast<Eigen::Index>(out_tris.size() + 2 * out_quads.size()), 3);
  Eigen::Index f = 0;
  // OpenVDB winds its polygons opposite to the outward normal convention.
  for (const auto& t : out_tris) out.faces.row(f++) << t[0], t[2], t[1];
  for (const auto& q : out_quads) {
    out.faces.row(f++) << q[0], q[2], q[1];
    out.faces.row(f++) << q[0], q[3], q[2];
  }
  MESHLM_CHECK(out.faces.rows() > 0, "watertight_surface: the iso-surface is empty");
  return out;
}

}  // namespace meshlm
