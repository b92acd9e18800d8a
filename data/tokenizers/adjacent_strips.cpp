#include "data/tokenizers/adjacent_strips.hpp"

#include <algorithm>
#include <cstdint>
#include <tuple>

namespace meshlm {
namespace {

struct EdgeEntry {
  std::int64_t edge;  // min * V + max
  int third;
  int face;
  bool operator<(const EdgeEntry& o) const { return std::tie(edge, third) < std::tie(o.edge, o.third); }
};

class EdgeTable {
 public:
  explicit EdgeTable(const QuantizedMesh& m) : num_vertices_(m.vertices.rows()) {
    entries_.reserve(static_cast<std::size_t>(m.faces.rows()) * 3);
    for (int f = 0; f < m.faces.rows(); ++f) {
      const int v[3] = {m.faces(f, 0), m.faces(f, 1), m.faces(f, 2)};
      entries_.push_back({key(v[0], v[1]), v[2], f});
      entries_.push_back({key(v[0], v[2]), v[1], f});
      entries_.push_back({key(v[1], v[2]), v[0], f});
    }
    std::sort(entries_.begin(), entries_.end());
  }

  // The unvisited face on edge (u, v) with the smallest third vertex, or -1.
  int first_unvisited(int u, int v, const std::vector<char>& visited, int* third) const {
    const std::int64_t k = key(u, v);
    auto it = std::lower_bound(entries_.begin(), entries_.end(), EdgeEntry{k, -1, -1});
    for (; it != entries_.end() && it->edge == k; ++it) {
      if (!visited[it->face]) {
        *third = it->third;
        return it->face;
      }
    }
    return -1;
  }

 private:
  std::int64_t key(int u, int v) const {
    if (u > v) std::swap(u, v);
    return static_cast<std::int64_t>(u) * num_vertices_ + v;
  }
  std::int64_t num_vertices_;
  std::vector<EdgeEntry> entries_;
};

}  // namespace

std::vector<Strip> adjacent_strips(const QuantizedMesh& sorted, bool allow_swap) {
  const int num_faces = static_cast<int>(sorted.faces.rows());
  const EdgeTable table(sorted);
  std::vector<char> visited(num_faces, 0);
  std::vector<Strip> strips;
  int next_start = 0;
  int remaining = num_faces;
  while (remaining > 0) {
    while (visited[next_start]) ++next_start;
    visited[next_start] = 1;
    --remaining;
    int a = sorted.faces(next_start, 0), b = sorted.faces(next_start, 1), c = sorted.faces(next_start, 2);
    Strip strip{{a, false}, {b, false}, {c, false}};
    while (remaining > 0) {
      int d = -1;
      int face = table.first_unvisited(b, c, visited, &d);
      bool swapped = false;
      if (face < 0 && allow_swap) {
        face = table.first_unvisited(a, c, visited, &d);
        swapped = true;
      }
      if (face < 0) break;
      visited[face] = 1;
      --remaining;
      strip.push_back({d, swapped});
      if (swapped) {
        b = c;  // current face (a, c, d)
      } else {
        a = b;  // current face (b, c, d)
        b = c;
      }
      c = d;
    }
    strips.push_back(std::move(strip));
  }
  return strips;
}

}  // namespace meshlm
