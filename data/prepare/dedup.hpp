// Finding assets with the same geometry (Objaverse holds many copies that
// differ only in texture or file format).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "data/mesh/mesh.hpp"

namespace meshlm {

// What dedup keeps of an item while it runs: not its mesh, so that memory
// does not grow with the number of assets.
struct DedupEntry {
  std::string uid;
  std::uint64_t key = 0;  // geometry_key
  Eigen::Index vertices = 0, faces = 0;
};

struct DedupResult {
  std::vector<int> group;                                  // per item: index of the item kept for its group
  std::vector<std::pair<std::string, std::string>> pairs;  // (kept uid, dropped uid)
};

// Exact key: a hash of the mesh quantized to `bins`, cleaned and sorted.
std::uint64_t geometry_key(const Mesh& normalized, int bins = 128);

// `normalized` is in the [-0.5, 0.5] box.
DedupEntry dedup_entry(const std::string& uid, const Mesh& normalized);

// Items are duplicates when their keys match, or when they have the same
// vertex and face counts and their vertices, sorted, differ by at most
// `tolerance` in every coordinate. Each group keeps its smallest uid.
// `mesh_of(i)` loads item i's normalized mesh; it is called only for items
// that share their counts with another, one such group at a time.
DedupResult find_duplicates(const std::vector<DedupEntry>& items, double tolerance,
                            const std::function<Mesh(int)>& mesh_of);

}  // namespace meshlm
