#include "data/tokenizers/adjacent_strips.hpp"

#include <algorithm>
#include <tuple>

namespace meshlm {
namespace {

// For each vertex u, the faces on edges (u, v) with u < v, as (v, third, face)
// sorted by (v, third): a bucket per vertex in one array (CSR), so a lookup
// is a short scan of one bucket instead of a search of all 3F entries.
class EdgeTable {
 public:
  explicit EdgeTable(const QuantizedMesh& m) : start_(m.vertices.rows() + 1, 0) {
    const int num_faces = static_cast<int>(m.faces.rows());
    for (int f = 0; f < num_faces; ++f) {
      ++start_[m.faces(f, 0) + 1];  // faces are ascending: (v0, v1), (v0, v2), (v1, v2)
      ++start_[m.faces(f, 0) + 1];
      ++start_[m.faces(f, 1) + 1];
    }
    for (std::size_t i = 1; i < start_.size(); ++i) start_[i] += start_[i - 1];
    entries_.resize(static_cast<std::size_t>(num_faces) * 3);
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (int f = 0; f < num_faces; ++f) {
      const int a = m.faces(f, 0), b = m.faces(f, 1), c = m.faces(f, 2);
      entries_[fill[a]++] = {b, c, f};
      entries_[fill[a]++] = {c, b, f};
      entries_[fill[b]++] = {c, a, f};
    }
    for (std::size_t u = 0; u + 1 < start_.size(); ++u)
      std::sort(entries_.begin() + start_[u], entries_.begin() + start_[u + 1]);
  }

  // The unvisited face on edge (u, v) with the smallest third vertex, or -1.
  int first_unvisited(int u, int v, const std::vector<char>& visited, int* third) const {
    if (u > v) std::swap(u, v);
    for (int k = start_[u]; k < start_[u + 1]; ++k) {
      const Entry& e = entries_[k];
      if (e.other == v && !visited[e.face]) {
        *third = e.third;
        return e.face;
      }
    }
    return -1;
  }

 private:
  struct Entry {
    int other;
    int third;
    int face;
    bool operator<(const Entry& o) const { return std::tie(other, third) < std::tie(o.other, o.third); }
  };
  std::vector<int> start_;
  std::vector<Entry> entries_;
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
