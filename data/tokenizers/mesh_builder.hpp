// Collects decoded vertices (merged by coordinates) and faces into a mesh.
#pragma once

#include <array>
#include <unordered_map>
#include <vector>

#include "data/mesh/clean.hpp"
#include "data/mesh/mesh.hpp"
#include "data/mesh/pack.hpp"

namespace meshlm {

class MeshBuilder {
 public:
  explicit MeshBuilder(int bins) : bins_(bins) {}

  int add_vertex(int x, int y, int z) {
    auto [it, inserted] = index_of_.emplace(pack3(x, y, z), static_cast<int>(vertices_.size()));
    if (inserted) vertices_.push_back({x, y, z});
    return it->second;
  }
  void add_face(int a, int b, int c) { faces_.push_back({a, b, c}); }

  // Cleaned, so that a face repeating a vertex or another face disappears
  // the same way it would from a loaded mesh.
  QuantizedMesh finish() const { return clean(quantized_mesh_from_lists(vertices_, faces_, bins_)); }

 private:
  int bins_;
  std::unordered_map<std::uint64_t, int> index_of_;  // callers pass coordinates in [0, bins)
  std::vector<std::array<int, 3>> vertices_;
  std::vector<std::array<int, 3>> faces_;
};

}  // namespace meshlm
