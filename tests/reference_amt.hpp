// A slow, literal transcription of the reference adjacent_mesh_tokenization
// loop (networkx common neighbours, a linear search of the unvisited face
// list), used as the oracle for the fast O(F log F) implementation.
#pragma once

#include <algorithm>
#include <array>
#include <set>
#include <vector>

#include "data/mesh/mesh.hpp"

namespace meshlm::test {

inline std::vector<int> reference_amt_tokens(const QuantizedMesh& sorted) {
  const int nv = static_cast<int>(sorted.vertices.rows());
  std::vector<std::set<int>> graph(nv);
  std::vector<std::array<int, 3>> unvisited;
  for (Eigen::Index f = 0; f < sorted.faces.rows(); ++f) {
    const std::array<int, 3> face{sorted.faces(f, 0), sorted.faces(f, 1), sorted.faces(f, 2)};
    unvisited.push_back(face);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (i != j) graph[face[i]].insert(face[j]);
  }
  std::vector<int> sequence;  // vertex ids, -1 for '&'
  while (!unvisited.empty()) {
    if (sequence.empty() || sequence.back() == -1) {
      sequence.insert(sequence.end(), unvisited.front().begin(), unvisited.front().end());
      unvisited.erase(unvisited.begin());
      continue;
    }
    const int a = sequence[sequence.size() - 2], b = sequence.back();
    std::vector<int> commons;
    std::set_intersection(graph[a].begin(), graph[a].end(), graph[b].begin(), graph[b].end(), std::back_inserter(commons));
    bool found = false;
    for (int c : commons) {
      std::array<int, 3> face{a, b, c};
      std::sort(face.begin(), face.end());
      auto it = std::find(unvisited.begin(), unvisited.end(), face);
      if (it != unvisited.end()) {
        unvisited.erase(it);
        sequence.push_back(c);
        found = true;
        break;
      }
    }
    if (!found) sequence.push_back(-1);
  }
  std::vector<int> tokens;
  for (int id : sequence) {
    if (id == -1) {
      tokens.push_back(sorted.bins);
    } else {
      for (int c = 0; c < 3; ++c) tokens.push_back(sorted.vertices(id, c));
    }
  }
  return tokens;
}

}  // namespace meshlm::test
