#include "data/mesh/merge_vertices.hpp"

#include <array>
#include <cmath>
#include <map>
#include <vector>

namespace meshlm {

Mesh merge_close_vertices(const Mesh& mesh, int digits) {
  const double scale = std::pow(10.0, digits);
  // Keys stay doubles: rounded values compare exactly, and a huge coordinate
  // cannot overflow an integer conversion.
  std::map<std::array<double, 3>, int> first_of_key;
  std::vector<int> remap(mesh.vertices.rows());
  std::vector<int> kept;
  for (Eigen::Index i = 0; i < mesh.vertices.rows(); ++i) {
    std::array<double, 3> key;
    for (int c = 0; c < 3; ++c) key[c] = std::nearbyint(mesh.vertices(i, c) * scale);
    auto [it, inserted] = first_of_key.emplace(key, static_cast<int>(kept.size()));
    if (inserted) kept.push_back(static_cast<int>(i));
    remap[i] = it->second;
  }
  Mesh out;
  out.vertices.resize(static_cast<Eigen::Index>(kept.size()), 3);
  for (std::size_t k = 0; k < kept.size(); ++k) out.vertices.row(k) = mesh.vertices.row(kept[k]);
  out.faces.resize(mesh.faces.rows(), 3);
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f)
    for (int c = 0; c < 3; ++c) out.faces(f, c) = remap[mesh.faces(f, c)];
  return out;
}

Mesh drop_unreferenced_vertices(const Mesh& mesh) {
  std::vector<int> remap(mesh.vertices.rows(), -1);
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f)
    for (int c = 0; c < 3; ++c) remap[mesh.faces(f, c)] = 0;
  int next = 0;
  for (int& r : remap)
    if (r == 0) r = next++;
  Mesh out;
  out.vertices.resize(next, 3);
  for (Eigen::Index i = 0; i < mesh.vertices.rows(); ++i)
    if (remap[i] >= 0) out.vertices.row(remap[i]) = mesh.vertices.row(i);
  out.faces.resize(mesh.faces.rows(), 3);
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f)
    for (int c = 0; c < 3; ++c) out.faces(f, c) = remap[mesh.faces(f, c)];
  return out;
}

}  // namespace meshlm
