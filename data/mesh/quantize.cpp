#include "data/mesh/quantize.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "data/mesh/merge_vertices.hpp"

namespace meshlm {

Mesh normalize_to_unit_box(const Mesh& mesh) {
  Mesh out = drop_unreferenced_vertices(mesh);
  MESHLM_CHECK(out.vertices.rows() > 0, "cannot normalize a mesh without referenced vertices");
  const Eigen::RowVector3d lo = out.vertices.colwise().minCoeff();
  const Eigen::RowVector3d hi = out.vertices.colwise().maxCoeff();
  const Eigen::RowVector3d centre = (lo + hi) / 2.0;
  const double extent = (hi - lo).maxCoeff();
  MESHLM_CHECK(extent > 0 && std::isfinite(extent), "cannot normalize a mesh whose bounding box has extent " << extent);
  for (Eigen::Index i = 0; i < out.vertices.rows(); ++i)
    for (int c = 0; c < 3; ++c)
      out.vertices(i, c) = std::clamp((out.vertices(i, c) - centre(c)) / extent, -0.5, 0.5);
  return out;
}

QuantizedMesh quantize(const Mesh& normalized, int bins) {
  MESHLM_CHECK(bins >= 2, "bins must be at least 2, got " << bins);
  QuantizedMesh q;
  q.bins = bins;
  q.vertices.resize(normalized.vertices.rows(), 3);
  for (Eigen::Index i = 0; i < normalized.vertices.rows(); ++i) {
    for (int c = 0; c < 3; ++c) {
      double t = (normalized.vertices(i, c) + 0.5) * bins;
      t -= 0.5;
      // nearbyint rounds half to even under the default rounding mode, as numpy does.
      const double r = std::clamp(std::nearbyint(t), 0.0, static_cast<double>(bins - 1));
      q.vertices(i, c) = static_cast<int>(r);
    }
  }
  q.faces = normalized.faces;
  return q;
}

Mesh dequantize(const QuantizedMesh& mesh) {
  Mesh out;
  out.vertices = mesh.vertices.cast<double>() / static_cast<double>(mesh.bins);
  out.vertices.array() -= 0.5;
  out.faces = mesh.faces;
  return out;
}

}  // namespace meshlm
