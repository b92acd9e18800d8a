// The watertight surface of the reference's export_to_watertight: an
// unsigned distance field on an N^3 grid over the mesh scaled into
// [-0.95, 0.95], its iso-surface at distance 2/N, mapped back. OpenVDB does
// both steps (meshToUnsignedDistanceField, volumeToMesh).
//
// The same field answers inside/outside for occupancy labels: a point is
// outside when the grid's border reaches it without crossing the iso-surface
// (a flood fill, as mesh2sdf fixes its signs), inside otherwise. For a closed
// mesh that is its solid grown by the iso distance; for an open one, the
// shell of that thickness around it, the solid the watertight surface bounds.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "data/mesh/mesh.hpp"

namespace meshlm {

using QueryPoints = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;

class WatertightVolume {
 public:
  // `resolution` = N (the reference's 2^octree_depth, 128 by default).
  WatertightVolume(const Mesh& mesh, int resolution);
  ~WatertightVolume();
  WatertightVolume(WatertightVolume&&) noexcept;
  WatertightVolume& operator=(WatertightVolume&&) noexcept;

  // The iso-surface, in the mesh's frame.
  Mesh surface() const;
  // 1 inside, 0 outside for each row (the mesh's frame); points beyond the
  // grid are outside. Exact farther than a voxel from the iso-surface.
  std::vector<std::uint8_t> inside(const QueryPoints& points) const;
  // One grid step and the iso distance, in the mesh's frame.
  double voxel_size() const;
  double iso_distance() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// WatertightVolume(mesh, resolution).surface().
Mesh watertight_surface(const Mesh& mesh, int resolution);

}  // namespace meshlm
