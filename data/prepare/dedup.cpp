#include "data/prepare/dedup.hpp"

#include <algorithm>
#include <array>
#include <map>
#include <numeric>

#include "core/fnv1a.hpp"
#include "data/mesh/clean.hpp"
#include "data/mesh/quantize.hpp"
#include "data/mesh/sort.hpp"

namespace meshlm {
namespace {

std::vector<std::array<double, 3>> sorted_vertices(const Mesh& m) {
  std::vector<std::array<double, 3>> v(m.vertices.rows());
  for (Eigen::Index i = 0; i < m.vertices.rows(); ++i) v[i] = {m.vertices(i, 2), m.vertices(i, 1), m.vertices(i, 0)};
  std::sort(v.begin(), v.end());
  return v;
}

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) { return parent[x] == x ? x : parent[x] = find(parent[x]); }
  void unite(int a, int b) { parent[find(a)] = find(b); }
};

}  // namespace

std::uint64_t geometry_key(const Mesh& normalized, int bins) {
  const QuantizedMesh q = sort_mesh(clean(quantize(normalized, bins)));
  Fnv1a h;
  h.add_int64(q.vertices.rows());
  for (Eigen::Index i = 0; i < q.vertices.rows(); ++i)
    for (int c = 0; c < 3; ++c) h.add_int64(q.vertices(i, c));
  for (Eigen::Index f = 0; f < q.faces.rows(); ++f)
    for (int c = 0; c < 3; ++c) h.add_int64(q.faces(f, c));
  return h.value();
}

DedupEntry dedup_entry(const std::string& uid, const Mesh& normalized) {
  return {uid, geometry_key(normalized), normalized.vertices.rows(), normalized.faces.rows()};
}

DedupResult find_duplicates(const std::vector<DedupEntry>& items, double tolerance,
                            const std::function<Mesh(int)>& mesh_of) {
  const int n = static_cast<int>(items.size());
  UnionFind uf(n);
  std::map<std::uint64_t, int> by_key;
  std::map<std::pair<Eigen::Index, Eigen::Index>, std::vector<int>> by_counts;
  for (int i = 0; i < n; ++i) {
    auto [it, inserted] = by_key.emplace(items[i].key, i);
    if (!inserted) uf.unite(i, it->second);
    by_counts[{items[i].vertices, items[i].faces}].push_back(i);
  }
  for (const auto& [counts, members] : by_counts) {
    if (members.size() < 2) continue;
    std::vector<std::vector<std::array<double, 3>>> sorted;
    for (int m : members) sorted.push_back(sorted_vertices(mesh_of(m)));
    for (std::size_t a = 0; a < members.size(); ++a) {
      for (std::size_t b = a + 1; b < members.size(); ++b) {
        const auto& va = sorted[a];
        const auto& vb = sorted[b];
        bool close = va.size() == vb.size();
        for (std::size_t k = 0; k < va.size() && close; ++k)
          for (int c = 0; c < 3; ++c) close = close && std::abs(va[k][c] - vb[k][c]) <= tolerance;
        if (close) uf.unite(members[a], members[b]);
      }
    }
  }
  // The kept item of a group: its smallest uid (stable across runs and shards).
  std::map<int, int> keeper;
  for (int i = 0; i < n; ++i) {
    const int root = uf.find(i);
    auto it = keeper.find(root);
    if (it == keeper.end() || items[i].uid < items[it->second].uid) keeper[root] = i;
  }
  DedupResult out;
  out.group.resize(n);
  for (int i = 0; i < n; ++i) {
    out.group[i] = keeper[uf.find(i)];
    if (out.group[i] != i) out.pairs.emplace_back(items[out.group[i]].uid, items[i].uid);
  }
  std::sort(out.pairs.begin(), out.pairs.end());
  return out;
}

}  // namespace meshlm
