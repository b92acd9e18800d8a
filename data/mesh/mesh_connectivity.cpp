#include "data/mesh/mesh_connectivity.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <unordered_map>

#include "core/error.hpp"
#include "data/mesh/point_index.hpp"

namespace meshlm {

double boundary_edge_share(const Faces& faces) {
  if (faces.rows() == 0) return std::numeric_limits<double>::quiet_NaN();
  std::unordered_map<std::uint64_t, int> uses;
  uses.reserve(static_cast<std::size_t>(faces.rows()) * 3);
  for (Eigen::Index f = 0; f < faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const auto a = static_cast<std::uint32_t>(faces(f, k)), b = static_cast<std::uint32_t>(faces(f, (k + 1) % 3));
      if (a == b) continue;  // a degenerate face's collapsed side is no edge
      ++uses[(std::uint64_t{std::min(a, b)} << 32) | std::max(a, b)];
    }
  if (uses.empty()) return std::numeric_limits<double>::quiet_NaN();
  long boundary = 0;
  for (const auto& [edge, n] : uses) boundary += n == 1;
  return static_cast<double>(boundary) / static_cast<double>(uses.size());
}

double near_vertex_share(const Vertices& vertices, double radius) {
  MESHLM_CHECK(radius >= 0, "near_vertex_share: negative radius " << radius);
  if (vertices.rows() == 0) return std::numeric_limits<double>::quiet_NaN();
  if (vertices.rows() == 1) return 0;
  const PointIndex index(vertices.cast<float>());
  // float positions: a neighbour exactly one bin away must not fall outside
  // by rounding.
  const double r = radius * (1 + 1e-5);
  long near = 0;
  for (Eigen::Index i = 0; i < vertices.rows(); ++i) {
    const auto x = static_cast<float>(vertices(i, 0)), y = static_cast<float>(vertices(i, 1)),
               z = static_cast<float>(vertices(i, 2));
    near += index.any_within(x, y, z, r, [i](Eigen::Index j) { return j != i; });
  }
  return static_cast<double>(near) / static_cast<double>(vertices.rows());
}

double near_miss_share(const Mesh& mesh, int bins) {
  MESHLM_CHECK(bins > 0, "near_miss_share: bins must be positive (got " << bins << ")");
  return near_vertex_share(mesh.vertices, 1.0 / bins);
}

}  // namespace meshlm
