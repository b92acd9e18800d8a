// The two mesh types every stage passes around.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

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

// Builds a QuantizedMesh from plain vertex and face lists, as decoders and
// tests collect them.
inline QuantizedMesh quantized_mesh_from_lists(const std::vector<std::array<int, 3>>& vertices,
                                               const std::vector<std::array<int, 3>>& faces, int bins) {
  QuantizedMesh m;
  m.bins = bins;
  m.vertices.resize(static_cast<Eigen::Index>(vertices.size()), 3);
  for (std::size_t i = 0; i < vertices.size(); ++i)
    for (int c = 0; c < 3; ++c) m.vertices(static_cast<Eigen::Index>(i), c) = vertices[i][c];
  m.faces.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t i = 0; i < faces.size(); ++i)
    for (int c = 0; c < 3; ++c) m.faces(static_cast<Eigen::Index>(i), c) = faces[i][c];
  return m;
}

}  // namespace meshlm
