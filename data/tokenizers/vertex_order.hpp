// Sort-order constraints on a vertex that is still being written, for the
// grammars: can the coordinates written so far still complete to a vertex
// whose place in the sort order lies in a given range?
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <numeric>
#include <vector>

#include "data/mesh/mesh.hpp"

#include "data/mesh/sort.hpp"

namespace meshlm {

// A vertex's place in the sort order: its coordinates as digits base `bins`,
// the primary sort axis most significant.
inline std::int64_t sort_rank(const std::array<int, 3>& xyz, const AxisOrder& axes, int bins) {
  std::int64_t r = 0;
  for (int axis : axes) r = r * bins + xyz[axis];
  return r;
}

// A mesh's vertices numbered in sort order, for the encoders that walk
// faces (bpt, edgebreaker): ties then go the same way however a file
// numbers the vertices. order[i] is the mesh vertex at place i, rank[v] the
// place of mesh vertex v, xyz[v] its coordinates.
struct SortedVertices {
  std::vector<std::array<int, 3>> xyz;
  std::vector<int> order, rank;
};

inline SortedVertices sort_vertices(const QuantizedMesh& mesh, const AxisOrder& axes, int bins) {
  const Eigen::Index nv = mesh.vertices.rows();
  SortedVertices s;
  s.xyz.resize(static_cast<std::size_t>(nv));
  for (Eigen::Index v = 0; v < nv; ++v) s.xyz[v] = {mesh.vertices(v, 0), mesh.vertices(v, 1), mesh.vertices(v, 2)};
  s.order.resize(static_cast<std::size_t>(nv));
  std::iota(s.order.begin(), s.order.end(), 0);
  std::sort(s.order.begin(), s.order.end(),
            [&](int a, int b) { return sort_rank(s.xyz[a], axes, bins) < sort_rank(s.xyz[b], axes, bins); });
  s.rank.resize(static_cast<std::size_t>(nv));
  for (Eigen::Index i = 0; i < nv; ++i) s.rank[s.order[i]] = static_cast<int>(i);
  return s;
}

inline std::int64_t num_ranks(int bins) { return static_cast<std::int64_t>(bins) * bins * bins; }

struct PartialVertex {
  std::array<int, 3> xyz{0, 0, 0};
  int written = 0;  // coordinates 0..written-1 are fixed, in stored order

  // Whether some completion has a rank in [lo, hi] (lo < 0 and hi past the end
  // are fine). Greedy over the digits from the most significant: the largest
  // completion not above hi, compared with lo.
  bool can_complete(std::int64_t lo, std::int64_t hi, const AxisOrder& axes, int bins) const {
    if (hi < 0 || lo > hi) return false;
    std::array<int, 3> hi_digits{};
    std::int64_t h = std::min(hi, num_ranks(bins) - 1);
    for (int k = 2; k >= 0; --k) {
      hi_digits[k] = static_cast<int>(h % bins);
      h /= bins;
    }
    std::int64_t best = -1;
    largest_at_most(axes, bins, hi_digits, 0, true, 0, &best);
    return best >= lo;
  }

  // The same test with `token` written as the next coordinate.
  bool can_complete_with(int token, std::int64_t lo, std::int64_t hi, const AxisOrder& axes, int bins) const {
    PartialVertex next = *this;
    next.xyz[written] = token;
    ++next.written;
    return next.can_complete(lo, hi, axes, bins);
  }

 private:
  void largest_at_most(const AxisOrder& axes, int bins, const std::array<int, 3>& hi, int k, bool tight,
                       std::int64_t prefix, std::int64_t* best) const {
    if (k == 3) {
      if (prefix > *best) *best = prefix;
      return;
    }
    const int axis = axes[k];
    const bool fixed = axis < written;
    if (!tight) {
      largest_at_most(axes, bins, hi, k + 1, false, prefix * bins + (fixed ? xyz[axis] : bins - 1), best);
      return;
    }
    if (fixed) {
      if (xyz[axis] > hi[k]) return;
      largest_at_most(axes, bins, hi, k + 1, xyz[axis] == hi[k], prefix * bins + xyz[axis], best);
      return;
    }
    largest_at_most(axes, bins, hi, k + 1, true, prefix * bins + hi[k], best);
    if (*best < 0 && hi[k] > 0) largest_at_most(axes, bins, hi, k + 1, false, prefix * bins + hi[k] - 1, best);
  }
};

}  // namespace meshlm
