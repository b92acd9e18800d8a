// The two mesh types every stage passes around.
#pragma once

#include <Eigen/Core>

namespace meshlm {

using Vertices = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using IntVertices = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;
using Faces = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

// A triangle mesh in float coordinates, as loaded or normalized.
struct Mesh {
  Vertices vertices;
  Faces faces;
};

// Integer coordinates in [0, bins). Produced by quantize + clean; `sort_mesh`
// puts it in the canonical order the sorted tokenizers expect.
struct QuantizedMesh {
  IntVertices vertices;
  Faces faces;
  int bins = 128;
};

}  // namespace meshlm
