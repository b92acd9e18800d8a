// The HDF5 dataset that `meshlm prepare` writes and the loader reads.
//
// Schema version 2, columnar so that 230K meshes are one file, not 230K
// datasets (N meshes, P points and Q occupancy queries each):
//   attrs   meshlm_schema = 2, points_per_mesh = P, occupancy_per_mesh = Q,
//           points_source, surface_resolution, sampling_seed (how the points
//           were made: generate and eval sample a mesh file the same way),
//           occupancy_uniform, occupancy_near, occupancy_near_sigma, occupancy_box,
//           occupancy_resolution
//   uid, source                 (N,) strings
//   vertex_offset, face_offset  (N+1,) int64: mesh i owns rows [off[i], off[i+1])
//   vertices                    (sum V, 3) float32, normalized to [-0.5, 0.5]
//   faces                       (sum F, 3) int32, indices local to each mesh
//   points                      (N, P, 6) float16: xyz + normal
//   num_vertices, num_faces     (N,) int32
//   sdf_chamfer                 (N,) float32 (-1 when the SDF check was off)
//   duplicates                  (N,) int32: copies of this mesh that were dropped
//   occupancy_points            (N, Q, 3) float16, the vertices' frame (when Q > 0)
//   occupancy_labels            (N, Q) uint8: 1 inside the watertight surface
// Version 1 (no occupancy, no sampling attributes) is refused with the
// command that rebuilds it.
#pragma once

#include <memory>
#include <string>

#include "data/mesh/mesh.hpp"
#include "data/mesh/point_cloud.hpp"
#include "data/mesh/surface_sampling.hpp"

namespace meshlm {

inline constexpr int kDatasetSchema = 2;

// What every record of a dataset holds and how it was made.
struct DatasetLayout {
  SurfaceSampling sampling;   // sampling.points: P
  OccupancySampling occupancy;
  bool has_occupancy = true;  // false: Q = 0, no occupancy columns
  int occupancy_per_mesh() const { return has_occupancy ? occupancy.count() : 0; }
  bool operator==(const DatasetLayout& o) const;
};

struct DatasetRecord {
  std::string uid;
  std::string source;
  Mesh mesh;
  PointCloud points;
  float sdf_chamfer = -1;
  int duplicates = 0;
  OccupancySamples occupancy;  // empty when the dataset stores none
};

// Appends records; the file appears under its name only when close()
// succeeds (written as `path`.tmp, then renamed), so an interrupted run
// never leaves a file that looks complete.
class DatasetWriter {
 public:
  DatasetWriter(const std::string& path, const DatasetLayout& layout);
  ~DatasetWriter();
  void append(const DatasetRecord& record);
  void close();
  long size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class DatasetReader {
 public:
  // Throws Error naming the file for a missing file, another schema
  // version, or missing columns.
  explicit DatasetReader(const std::string& path);
  ~DatasetReader();
  long size() const;
  int points_per_mesh() const;
  const DatasetLayout& layout() const;
  DatasetRecord read(long index) const;
  // Throws Error naming the file and column unless every column has the rows
  // the offsets promise, the offsets ascend, and the first and last records
  // read: a truncated or half-written file fails here, not mid-run.
  void verify() const;
  const std::string& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace meshlm
