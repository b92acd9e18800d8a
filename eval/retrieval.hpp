// The lookup table every evaluation is shown beside: for an evaluated point
// cloud, the training mesh whose stored point cloud is nearest by Chamfer
// distance; and for a generation, the training mesh nearest to it, which
// says whether the model copied or made something new.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "data/mesh/mesh.hpp"
#include "data/mesh/point_cloud.hpp"
#include "data/mesh/point_index.hpp"

namespace meshlm {

struct RetrievalOptions {
  int points = 1024;  // per cloud and per mesh surface compared
  std::uint64_t seed = 0;
  int threads = 0;    // 0: all cores
};

struct RetrievalMatch {
  long index = -1;  // into the training set
  std::string uid;
  double distance = 0;  // Chamfer, both ways, unsquared
};

class RetrievalIndex {
 public:
  // Reads every record of `train_h5` once: its stored cloud's first points
  // and samples of its mesh's surface.
  RetrievalIndex(const std::string& train_h5, const RetrievalOptions& options = {});
  ~RetrievalIndex();
  long size() const;
  // The training record whose stored cloud is nearest to `cloud` (a stored
  // cloud of the same dataset kind, the [-0.5, 0.5] frame).
  RetrievalMatch nearest_cloud(const PointCloud& cloud) const;
  // The training mesh whose surface is nearest to `mesh`'s.
  RetrievalMatch nearest_mesh(const Mesh& mesh) const;
  // What an exact copy of training mesh `index` scores in nearest_mesh (the
  // distance nearest_mesh gives that mesh itself). nearest_mesh samples fewer
  // points than the metrics, so this floor is higher than theirs.
  double copy_floor(long index) const;
  const Mesh& mesh(long index) const;

 private:
  RetrievalMatch nearest(const Points3& query, bool clouds) const;
  double distance(const Points3& query, const PointIndex& query_index, std::size_t entry, bool clouds) const;
  Points3 query_surface(const Mesh& mesh) const;  // nearest_mesh's sampling of a mesh
  struct Entry;
  std::vector<Entry> entries_;
  RetrievalOptions options_;
};

}  // namespace meshlm
