#include "data/mesh/clean.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <unordered_map>
#include <unordered_set>
#include <map>
#include <set>
#include <vector>

#include "core/error.hpp"
#include "data/mesh/merge_vertices.hpp"
#include "data/mesh/pack.hpp"

namespace meshlm {
namespace {

bool has_zero_area(const IntVertices& v, int a, int b, int c) {
  std::int64_t e1[3], e2[3];
  for (int k = 0; k < 3; ++k) {
    e1[k] = v(b, k) - v(a, k);
    e2[k] = v(c, k) - v(a, k);
  }
  return e1[1] * e2[2] - e1[2] * e2[1] == 0 && e1[2] * e2[0] - e1[0] * e2[2] == 0 &&
         e1[0] * e2[1] - e1[1] * e2[0] == 0;
}

}  // namespace

QuantizedMesh clean(const QuantizedMesh& mesh) {
  MESHLM_CHECK(mesh.bins <= kPackLimit && mesh.vertices.rows() < kPackLimit,
               "clean: at most 2^21 bins and vertices, got " << mesh.bins << " and " << mesh.vertices.rows());
  // Merge vertices with equal coordinates (first occurrence wins).
  std::unordered_map<std::uint64_t, int> index_of;
  index_of.reserve(static_cast<std::size_t>(mesh.vertices.rows()));
  std::vector<int> remap(mesh.vertices.rows());
  std::vector<std::array<int, 3>> merged;
  for (Eigen::Index i = 0; i < mesh.vertices.rows(); ++i) {
    const std::array<int, 3> xyz{mesh.vertices(i, 0), mesh.vertices(i, 1), mesh.vertices(i, 2)};
    MESHLM_CHECK(xyz[0] >= 0 && xyz[1] >= 0 && xyz[2] >= 0 && xyz[0] < mesh.bins && xyz[1] < mesh.bins && xyz[2] < mesh.bins,
                 "clean: vertex " << i << " lies outside [0, " << mesh.bins << ")");
    auto [it, inserted] = index_of.emplace(pack3(xyz[0], xyz[1], xyz[2]), static_cast<int>(merged.size()));
    if (inserted) merged.push_back(xyz);
    remap[i] = it->second;
  }
  IntVertices vertices(static_cast<Eigen::Index>(merged.size()), 3);
  for (std::size_t i = 0; i < merged.size(); ++i)
    for (int c = 0; c < 3; ++c) vertices(i, c) = merged[i][c];

  // Drop degenerate and duplicate faces.
  std::unordered_set<std::uint64_t> seen;
  seen.reserve(static_cast<std::size_t>(mesh.faces.rows()));
  std::vector<std::array<int, 3>> faces;
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    const int a = remap[mesh.faces(f, 0)], b = remap[mesh.faces(f, 1)], c = remap[mesh.faces(f, 2)];
    if (a == b || b == c || a == c || has_zero_area(vertices, a, b, c)) continue;
    std::array<int, 3> key{a, b, c};
    std::sort(key.begin(), key.end());
    if (!seen.insert(pack3(key[0], key[1], key[2])).second) continue;
    faces.push_back({a, b, c});
  }

  // Drop unreferenced vertices, keeping the order of the rest.
  std::vector<int> used(vertices.rows(), -1);
  for (const auto& f : faces)
    for (int v : f) used[v] = 0;
  int next = 0;
  for (int& u : used)
    if (u == 0) u = next++;

  QuantizedMesh out;
  out.bins = mesh.bins;
  out.vertices.resize(next, 3);
  for (Eigen::Index i = 0; i < vertices.rows(); ++i)
    if (used[i] >= 0) out.vertices.row(used[i]) = vertices.row(i);
  out.faces.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int c = 0; c < 3; ++c) out.faces(f, c) = used[faces[f][c]];
  return out;
}

Mesh clean(const Mesh& mesh) {
  std::map<std::array<double, 3>, int> index_of;
  std::vector<int> remap(mesh.vertices.rows());
  std::vector<Eigen::Index> first;
  for (Eigen::Index i = 0; i < mesh.vertices.rows(); ++i) {
    const std::array<double, 3> key{mesh.vertices(i, 0), mesh.vertices(i, 1), mesh.vertices(i, 2)};
    auto [it, inserted] = index_of.emplace(key, static_cast<int>(first.size()));
    if (inserted) first.push_back(i);
    remap[i] = it->second;
  }
  std::set<std::array<int, 3>> seen;
  std::vector<std::array<int, 3>> faces;
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    const int a = remap[mesh.faces(f, 0)], b = remap[mesh.faces(f, 1)], c = remap[mesh.faces(f, 2)];
    if (a == b || b == c || a == c) continue;
    const Eigen::Vector3d pa = mesh.vertices.row(first[a]), pb = mesh.vertices.row(first[b]), pc = mesh.vertices.row(first[c]);
    const Eigen::Vector3d e1 = pb - pa, e2 = pc - pa;
    if (e1.y() * e2.z() - e1.z() * e2.y() == 0 && e1.z() * e2.x() - e1.x() * e2.z() == 0 && e1.x() * e2.y() - e1.y() * e2.x() == 0)
      continue;
    std::array<int, 3> key{a, b, c};
    std::sort(key.begin(), key.end());
    if (seen.insert(key).second) faces.push_back({a, b, c});
  }
  Mesh merged;
  merged.vertices.resize(static_cast<Eigen::Index>(first.size()), 3);
  for (std::size_t i = 0; i < first.size(); ++i) merged.vertices.row(i) = mesh.vertices.row(first[i]);
  merged.faces.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) merged.faces.row(f) << faces[f][0], faces[f][1], faces[f][2];
  return drop_unreferenced_vertices(merged);
}

}  // namespace meshlm
