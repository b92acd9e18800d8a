// The lookup table every evaluation is shown beside: for an evaluated point
// cloud, the training mesh whose stored point cloud is nearest by Chamfer
// distance; and for a generation, the training mesh nearest to it, which
// says whether the model copied or made something new.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "data/mesh/mesh.hpp"
#include "data/reference_neighbours.hpp"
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
  // cloud of the same dataset kind, the [-0.5, 0.5] frame). `except_uid`:
  // records of that uid are passed over (a training shape's reference is
  // another mesh, as in training).
  RetrievalMatch nearest_cloud(const PointCloud& cloud, const std::string& except_uid = "") const;
  // The k training records whose stored clouds are nearest to record
  // `index`'s, nearest first, leaving out the record itself and any other
  // record of its uid (leave-one-out: a training mesh's references for
  // model.reference, issue 41). Throws when fewer than k others exist.
  std::vector<RetrievalMatch> nearest_other_clouds(long index, int k) const;
  // The k records whose stored clouds are nearest to `cloud`, nearest first,
  // records of `except_uid` passed over.
  std::vector<RetrievalMatch> nearest_clouds(const PointCloud& cloud, int k, const std::string& except_uid = "") const;
  // The training mesh whose surface is nearest to `mesh`'s.
  RetrievalMatch nearest_mesh(const Mesh& mesh) const;
  // What an exact copy of training mesh `index` scores in nearest_mesh (the
  // distance nearest_mesh gives that mesh itself). nearest_mesh samples fewer
  // points than the metrics, so this floor is higher than theirs.
  double copy_floor(long index) const;
  // nearest_mesh's distance between `mesh` and training mesh `index` (what a
  // generation is from the reference it edited; copy_floor is a copy's).
  double mesh_distance(const Mesh& mesh, long index) const;
  // The same between `mesh` and a mesh that is not a training record (a
  // reference stretched to its shape's cloud); surface_distance(m, m) is
  // that mesh's copy floor.
  double surface_distance(const Mesh& mesh, const Mesh& other) const;
  const Mesh& mesh(long index) const;
  const std::string& uid(long index) const;

 private:
  RetrievalMatch nearest(const Points3& query, bool clouds, const std::string& except_uid = "") const;
  std::vector<RetrievalMatch> k_nearest_clouds(const Points3& query, int k, const std::string& except_uid,
                                               const std::string& who) const;
  std::vector<double> distances(const Points3& query, bool clouds) const;
  double distance(const Points3& query, const PointIndex& query_index, std::size_t entry, bool clouds) const;
  Points3 query_surface(const Mesh& mesh) const;  // nearest_mesh's sampling of a mesh
  struct Entry;
  std::vector<Entry> entries_;
  RetrievalOptions options_;
};

// Every training record's k nearest other records by stored cloud (the
// references of model.reference), in file order. A record whose uid is in a
// `held_out` split is refused (a held-out mesh would become a reference).
// With `queries_h5`, the rows are that split's records instead (validation's
// references), each with its k nearest training records.
ReferenceNeighbours find_reference_neighbours(const std::string& train_h5, const std::vector<std::string>& held_out, int k,
                                              const RetrievalOptions& options = {}, const std::string& queries_h5 = "");
// The same over an index already built from `train_h5`.
ReferenceNeighbours find_reference_neighbours(const RetrievalIndex& index, const std::string& train_h5,
                                              const std::vector<std::string>& held_out, int k, const std::string& queries_h5 = "");

}  // namespace meshlm
