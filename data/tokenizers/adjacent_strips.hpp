// The strip walk shared by amt, amt_swap and polygen_amt.
#pragma once

#include <vector>

#include "data/mesh/mesh.hpp"

namespace meshlm {

struct StripStep {
  int vertex;
  bool swap;  // reached by amt_swap's swap step: face (a, c, d) instead of (b, c, d)
};
// The first three steps of a strip are its starting face, ascending.
using Strip = std::vector<StripStep>;

// Walks a sorted mesh as the reference AMT does: start at the first unvisited
// face in sorted order; with current face (a, b, c), add the unvisited face
// (b, c, d) of smallest d; with `allow_swap`, failing that, the unvisited face
// (a, c, d) of smallest d; failing both, the strip ends. Every face appears in
// exactly one strip. O(F log F): faces are found through a sorted edge table.
std::vector<Strip> adjacent_strips(const QuantizedMesh& sorted, bool allow_swap);

}  // namespace meshlm
