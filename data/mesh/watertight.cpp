#include "data/mesh/watertight.hpp"

#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <array>
#include <cmath>
#include <mutex>
#include <vector>

#include "core/error.hpp"
#include "data/mesh/vdb_polygons.hpp"

namespace meshlm {

namespace {

// Grid points kept beyond [0, N] on each side, so that the border the flood
// fill starts from lies outside the iso-surface at any resolution, and the
// uniform occupancy box (a little larger than the mesh's) stays on the grid.
constexpr int kPad = 6;

}  // namespace

struct WatertightVolume::Impl {
  int resolution = 0;
  Eigen::RowVector3d centre;
  double scale = 1, voxel = 1, iso = 1;  // voxel and iso in the scaled frame
  openvdb::FloatGrid::Ptr udf;
  // Signed distance to the iso-surface on the dense grid [-kPad, N + kPad]^3
  // (negative inside), filled on the first inside() call.
  mutable std::vector<float> signed_distance;

  int side() const { return resolution + 2 * kPad + 1; }
  std::size_t at(int i, int j, int k) const {
    const auto s = static_cast<std::size_t>(side());
    return (static_cast<std::size_t>(i) * s + static_cast<std::size_t>(j)) * s + static_cast<std::size_t>(k);
  }
  void fill_signed_distance() const;
};

void WatertightVolume::Impl::fill_signed_distance() const {
  const int s = side();
  const std::size_t n = static_cast<std::size_t>(s) * s * s;
  std::vector<float> distance(n);
  auto accessor = udf->getConstAccessor();
  for (int i = 0; i < s; ++i)
    for (int j = 0; j < s; ++j)
      for (int k = 0; k < s; ++k)
        distance[at(i, j, k)] = accessor.getValue(openvdb::Coord(i - kPad, j - kPad, k - kPad));
  // Outside: reachable from the border through points farther than the iso
  // distance from the mesh (6-connected).
  std::vector<std::uint8_t> outside(n, 0);
  std::vector<std::array<int, 3>> stack;
  auto visit = [&](int i, int j, int k) {
    if (i < 0 || j < 0 || k < 0 || i >= s || j >= s || k >= s) return;
    const std::size_t a = at(i, j, k);
    if (outside[a] || distance[a] <= iso) return;
    outside[a] = 1;
    stack.push_back({i, j, k});
  };
  for (int i = 0; i < s; ++i)
    for (int j = 0; j < s; ++j) {
      visit(0, i, j), visit(s - 1, i, j), visit(i, 0, j), visit(i, s - 1, j), visit(i, j, 0), visit(i, j, s - 1);
    }
  while (!stack.empty()) {
    const auto [i, j, k] = stack.back();
    stack.pop_back();
    visit(i - 1, j, k), visit(i + 1, j, k), visit(i, j - 1, k), visit(i, j + 1, k), visit(i, j, k - 1), visit(i, j, k + 1);
  }
  signed_distance.resize(n);
  for (std::size_t a = 0; a < n; ++a) {
    const float d = distance[a] - static_cast<float>(iso);
    signed_distance[a] = outside[a] ? d : -std::abs(d);
  }
}

WatertightVolume::WatertightVolume(const Mesh& mesh, int resolution) : impl_(std::make_unique<Impl>()) {
  static std::once_flag init;
  std::call_once(init, [] { openvdb::initialize(); });
  MESHLM_CHECK(resolution >= 8, "watertight resolution must be at least 8, got " << resolution);
  MESHLM_CHECK(mesh.faces.rows() > 0, "watertight_surface: mesh has no faces");
  const Eigen::RowVector3d lo = mesh.vertices.colwise().minCoeff(), hi = mesh.vertices.colwise().maxCoeff();
  Impl& v = *impl_;
  v.resolution = resolution;
  v.centre = (lo + hi) * 0.5;
  const double extent = (hi - lo).maxCoeff();
  MESHLM_CHECK(extent > 0, "watertight_surface: mesh has no extent");
  v.scale = 2.0 * 0.95 / extent;  // into [-0.95, 0.95]
  v.voxel = 2.0 / resolution;     // the grid spans [-1, 1]
  v.iso = 2.0 / resolution;

  // World space shifted by +1, so that grid point i sits at -1 + i * voxel
  // in the scaled frame, as mesh2sdf's grid.
  std::vector<openvdb::Vec3s> points(mesh.vertices.rows());
  for (Eigen::Index i = 0; i < mesh.vertices.rows(); ++i) {
    const Eigen::RowVector3d p = (mesh.vertices.row(i) - v.centre) * v.scale;
    points[i] = openvdb::Vec3s(static_cast<float>(p(0) + 1), static_cast<float>(p(1) + 1), static_cast<float>(p(2) + 1));
  }
  std::vector<openvdb::Vec3I> triangles(mesh.faces.rows());
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f)
    triangles[f] = openvdb::Vec3I(mesh.faces(f, 0), mesh.faces(f, 1), mesh.faces(f, 2));
  std::vector<openvdb::Vec4I> quads;
  const openvdb::math::Transform::Ptr xform = openvdb::math::Transform::createLinearTransform(v.voxel);
  // A band of 3 voxels holds the iso-value of one voxel with room to spare.
  v.udf = openvdb::tools::meshToUnsignedDistanceField<openvdb::FloatGrid>(*xform, points, triangles, quads, 3.0f);
}

WatertightVolume::~WatertightVolume() = default;
WatertightVolume::WatertightVolume(WatertightVolume&&) noexcept = default;
WatertightVolume& WatertightVolume::operator=(WatertightVolume&&) noexcept = default;

double WatertightVolume::voxel_size() const { return impl_->voxel / impl_->scale; }
double WatertightVolume::iso_distance() const { return impl_->iso / impl_->scale; }

Mesh WatertightVolume::surface() const {
  const Impl& v = *impl_;
  std::vector<openvdb::Vec3s> out_points;
  std::vector<openvdb::Vec3I> out_tris;
  std::vector<openvdb::Vec4I> out_quads;
  openvdb::tools::volumeToMesh(*v.udf, out_points, out_tris, out_quads, v.iso, 0.0);
  // volumeToMesh returns world coordinates; back to the input frame.
  // OpenVDB's own winding: normals away from the band around the surface,
  // so the outer shell faces outward, as the reference's shell does
  // (skimage 0.19's marching cubes of |sdf|, measured on a ball: every outer
  // face outward). The normals of clouds sampled from it (points source
  // "watertight") are the reference's; before, they were reversed.
  Mesh out = mesh_from_vdb_polygons(out_points, out_tris, out_quads,
                                    [&](double world, int c) { return (world - 1.0) / v.scale + v.centre(c); });
  MESHLM_CHECK(out.faces.rows() > 0, "watertight_surface: the iso-surface is empty");
  return out;
}

std::vector<std::uint8_t> WatertightVolume::inside(const QueryPoints& points) const {
  const Impl& v = *impl_;
  if (v.signed_distance.empty()) v.fill_signed_distance();
  const int s = v.side();
  std::vector<std::uint8_t> out(static_cast<std::size_t>(points.rows()), 0);
  for (Eigen::Index r = 0; r < points.rows(); ++r) {
    // Index coordinates on the dense grid: world (scaled + 1) over the voxel.
    double g[3];
    int base[3];
    bool on_grid = true;
    for (int c = 0; c < 3; ++c) {
      g[c] = ((points(r, c) - v.centre(c)) * v.scale + 1.0) / v.voxel + kPad;
      base[c] = static_cast<int>(std::floor(g[c]));
      on_grid = on_grid && base[c] >= 0 && base[c] + 1 < s;
      g[c] -= base[c];
    }
    if (!on_grid) continue;
    double value = 0;
    for (int corner = 0; corner < 8; ++corner) {
      double w = 1;
      int idx[3];
      for (int c = 0; c < 3; ++c) {
        const int bit = (corner >> c) & 1;
        idx[c] = base[c] + bit;
        w *= bit ? g[c] : 1 - g[c];
      }
      value += w * v.signed_distance[v.at(idx[0], idx[1], idx[2])];
    }
    out[static_cast<std::size_t>(r)] = value < 0 ? 1 : 0;
  }
  return out;
}

Mesh watertight_surface(const Mesh& mesh, int resolution) { return WatertightVolume(mesh, resolution).surface(); }

}  // namespace meshlm
