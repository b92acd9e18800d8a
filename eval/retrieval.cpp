#include "eval/retrieval.hpp"

#include <limits>
#include <mutex>

#include "core/error.hpp"
#include "core/parallel_for.hpp"
#include "data/dataset.hpp"
#include "data/mesh/chamfer.hpp"

namespace meshlm {

struct RetrievalIndex::Entry {
  std::string uid;
  Mesh mesh;
  std::unique_ptr<PointIndex> cloud, surface;
  Points3 cloud_points, surface_points;
};

namespace {

Points3 first_points(const PointCloud& cloud, int count) {
  const Eigen::Index n = std::min<Eigen::Index>(count, cloud.rows());
  return cloud.topRows(n).leftCols<3>();
}

}  // namespace

RetrievalIndex::RetrievalIndex(const std::string& train_h5, const RetrievalOptions& options) : options_(options) {
  MESHLM_CHECK(options.points > 0, "retrieval: points must be positive");
  const DatasetReader reader(train_h5);
  MESHLM_CHECK(reader.size() > 0, train_h5 << ": no training meshes to retrieve from");
  entries_.resize(static_cast<std::size_t>(reader.size()));
  for (long i = 0; i < reader.size(); ++i) {
    DatasetRecord r = reader.read(i);
    Entry& e = entries_[static_cast<std::size_t>(i)];
    e.uid = r.uid;
    e.cloud_points = first_points(r.points, options.points);
    e.mesh = std::move(r.mesh);
  }
  parallel_for(entries_.size(), options.threads, [&](std::size_t i) {
    Entry& e = entries_[i];
    e.surface_points = sample_surface(e.mesh, options_.points, options_.seed + i).leftCols<3>();
    e.cloud = std::make_unique<PointIndex>(e.cloud_points);
    e.surface = std::make_unique<PointIndex>(e.surface_points);
  });
}

RetrievalIndex::~RetrievalIndex() = default;

long RetrievalIndex::size() const { return static_cast<long>(entries_.size()); }

const Mesh& RetrievalIndex::mesh(long index) const { return entries_.at(static_cast<std::size_t>(index)).mesh; }

double RetrievalIndex::distance(const Points3& query, const PointIndex& query_index, std::size_t entry, bool clouds) const {
  const Entry& e = entries_[entry];
  return mean_nearest_distance(query, clouds ? *e.cloud : *e.surface) +
         mean_nearest_distance(clouds ? e.cloud_points : e.surface_points, query_index);
}

Points3 RetrievalIndex::query_surface(const Mesh& mesh) const {
  return sample_surface(mesh, options_.points, options_.seed + 7777777).leftCols<3>();
}

RetrievalMatch RetrievalIndex::nearest(const Points3& query, bool clouds) const {
  const PointIndex query_index(query);
  std::vector<double> distance(entries_.size());
  parallel_for(entries_.size(), options_.threads,
               [&](std::size_t i) { distance[i] = this->distance(query, query_index, i, clouds); });
  RetrievalMatch best;
  best.distance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < distance.size(); ++i)
    if (distance[i] < best.distance) {
      best.distance = distance[i];
      best.index = static_cast<long>(i);
    }
  best.uid = entries_[static_cast<std::size_t>(best.index)].uid;
  return best;
}

RetrievalMatch RetrievalIndex::nearest_cloud(const PointCloud& cloud) const {
  return nearest(first_points(cloud, options_.points), true);
}

double RetrievalIndex::copy_floor(long index) const {
  const Points3 query = query_surface(mesh(index));
  return distance(query, PointIndex(query), static_cast<std::size_t>(index), false);
}

RetrievalMatch RetrievalIndex::nearest_mesh(const Mesh& mesh) const { return nearest(query_surface(mesh), false); }

}  // namespace meshlm
