#include "data/mesh/triangle_set.hpp"

#include <algorithm>

namespace meshlm {

std::vector<std::array<int, 9>> triangle_set(const QuantizedMesh& mesh) {
  std::vector<std::array<int, 9>> out(mesh.faces.rows());
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    std::array<std::array<int, 3>, 3> corners;
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) corners[k][c] = mesh.vertices(mesh.faces(f, k), c);
    std::sort(corners.begin(), corners.end());
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) out[f][3 * k + c] = corners[k][c];
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::array<int, 9>> oriented_triangle_set(const QuantizedMesh& mesh) {
  std::vector<std::array<int, 9>> out(mesh.faces.rows());
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    std::array<std::array<int, 3>, 3> corners;
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) corners[k][c] = mesh.vertices(mesh.faces(f, k), c);
    std::rotate(corners.begin(), std::min_element(corners.begin(), corners.end()), corners.end());
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) out[f][3 * k + c] = corners[k][c];
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool same_triangles(const QuantizedMesh& a, const QuantizedMesh& b) {
  return a.vertices.rows() == b.vertices.rows() && triangle_set(a) == triangle_set(b);
}

}  // namespace meshlm
