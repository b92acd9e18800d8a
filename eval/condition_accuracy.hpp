// Does a generation follow its point-cloud condition? Its Chamfer distance to
// every ground truth of the evaluated set: it is counted right when its own
// target is the nearest. A model that memorized sequences without reading
// the condition produces another sample's shape and is counted wrong, which
// a CD against the own target alone shows only as "poor".
#pragma once

#include <cstdint>
#include <vector>

#include "data/mesh/mesh.hpp"

namespace meshlm {

struct ConditionOptions {
  // Fewer than the metrics' 10000: telling shapes apart needs less than
  // measuring them, and the cost grows with the square of the set.
  int samples = 2000;
  std::uint64_t seed = 0;
};

struct ConditionMatch {
  long nearest = -1;           // index into the truths; -1 without a generation
  double nearest_distance = 0; // Chamfer (both ways, unsquared) to it
  double own_distance = 0;     // to the generation's own target
  bool correct() const { return nearest >= 0 && own_distance <= nearest_distance; }
};

// generated[i] (nullptr when sample i produced no mesh) against truths[j] for
// every j; truths[i] is the target of generated[i].
std::vector<ConditionMatch> match_conditions(const std::vector<const Mesh*>& generated, const std::vector<Mesh>& truths,
                                             const ConditionOptions& options = {});

}  // namespace meshlm
