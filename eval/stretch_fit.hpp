// A retrieved mesh stretched per axis toward the input cloud (issue 41). A
// training mesh of the same family as a shape often differs from it mostly
// in its proportions (docs/results/reference.md, thirteenth try), and a
// stretch keeps the mesh's faces and the order of its coordinates, so the
// stretched mesh is still a reference a copying decoder can follow. The fit
// sees the input cloud only, never the truth.
#pragma once

#include <cstdint>
#include <string>

#include "data/mesh/mesh.hpp"
#include "data/mesh/point_cloud.hpp"

namespace meshlm {

struct StretchFitOptions {
  // Each axis's factor lies in [1 / (1 + max_scale), 1 + max_scale].
  // 0.5: 6.30 against 6.41 at 0.25 and 6.26 at 1.0 on the 64 unseen shapes
  // (docs/results/reference.md, "The stretch fitted in eval").
  double max_scale = 0.5;
  int bins = 128;       // the result is quantized and cleaned as the model would emit it
  int samples = 2000;   // surface samples per score, and cloud points compared
  std::uint64_t seed = 0;
  int max_evaluations = 120;
};

struct StretchFit {
  // Applied before the mesh is brought back to the unit box, so that factors
  // equal on all axes are the identity.
  Eigen::Vector3d factors = Eigen::Vector3d::Ones();
  QuantizedMesh quantized;       // stretched, in the unit box, quantized and cleaned: the tokens' mesh
  Mesh mesh;                     // the same dequantized
  double score = 0;              // two-way Chamfer of its surface samples to the cloud
  double unstretched_score = 0;  // the same for `mesh` as given (factors 1)
  int evaluations = 0;           // meshes scored
};

// The stretch of `mesh` (in the [-0.5, 0.5] frame) whose surface lies
// nearest `cloud` (a stored cloud, same frame), found from the factors that
// match the two bounding boxes by a coordinate search in log space. Never
// scores worse than the mesh unstretched, which it keeps when nothing is
// nearer. `source` names the mesh in errors.
StretchFit fit_stretch(const Mesh& mesh, const PointCloud& cloud, const StretchFitOptions& options, const std::string& source);

// `mesh` stretched by `factors`, back in the unit box, quantized to `bins`
// and cleaned (what fit_stretch scores, dequantized).
QuantizedMesh stretch_mesh(const Mesh& mesh, const Eigen::Vector3d& factors, int bins, const std::string& source);

}  // namespace meshlm
