// The paper's mesh metrics on surface samples (Table 1 of MeshAnything V2):
// Chamfer distance, edge Chamfer distance and normal consistency, plus the
// sampling floor. Both meshes are expected in the normalized [-0.5, 0.5] frame.
#pragma once

#include <cstdint>

#include "data/mesh/mesh.hpp"
#include "data/mesh/point_cloud.hpp"

namespace meshlm {

struct MetricOptions {
  int samples = 10000;        // per mesh, uniform by area
  double cos_threshold = 0.2; // |cos| below this between near normals marks an edge
  double edge_radius_100k = 0.004;
  std::uint64_t seed = 0;
  // 0.004 at 100K samples, scaled so that the edge band holds about as many
  // samples at any count (0.0126 at 10K).
  double edge_radius() const;
};

struct MeshMetrics {
  double cd = 0;   // mean NN distance both ways, summed (unsquared): cd_precision + cd_completeness
  // CD's two directions, so that a reader sees whether a change removed
  // strays or filled holes: from the first set (the generation) to the
  // second (the truth), large where it puts surface the truth has not; and
  // from the truth to the generation, large where parts are missing.
  double cd_precision = 0, cd_completeness = 0;
  double ecd = 0;  // the same between edge samples; NaN when a mesh has none
  double nc = 0;   // mean |cos| of normals to the nearest sample's, both ways averaged
  long edge_samples_a = 0, edge_samples_b = 0;
};

// Metrics between two sampled clouds (rows x y z nx ny nz).
MeshMetrics compare_samples(const PointCloud& a, const PointCloud& b, const MetricOptions& o);

// Samples both meshes (seeds differ per mesh) and compares them.
MeshMetrics compare_meshes(const Mesh& generated, const Mesh& truth, const MetricOptions& o);

// Ground truth against an independent resampling of itself: the value a
// perfect generation would get, the floor against which methods are read.
MeshMetrics sampling_floor(const Mesh& truth, const MetricOptions& o);

// Rows of `cloud` that are edge samples (see MetricOptions).
std::vector<Eigen::Index> edge_samples(const PointCloud& cloud, double radius, double cos_threshold);

}  // namespace meshlm
