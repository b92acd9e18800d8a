// Finding assets with the same geometry (Objaverse holds many copies that
// differ only in texture or file format).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "data/mesh/mesh.hpp"

namespace meshlm {

struct DedupItem {
  std::string uid;
  Mesh normalized;  // in the [-0.5, 0.5] box
};

struct DedupResult {
  std::vector<int> group;                                  // per item: index of the item kept for its group
  std::vector<std::pair<std::string, std::string>> pairs;  // (kept uid, dropped uid)
};

// Exact key: a hash of the mesh quantized to `bins`, cleaned and sorted.
std::uint64_t geometry_key(const Mesh& normalized, int bins = 128);

// Items are duplicates when their keys match, or when they have the same
// vertex and face counts and their vertices, sorted, differ by at most
// `tolerance` in every coordinate. Each group keeps its smallest uid.
DedupResult find_duplicates(const std::vector<DedupItem>& items, double tolerance);

}  // namespace meshlm
