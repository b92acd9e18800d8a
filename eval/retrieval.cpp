#include "eval/retrieval.hpp"

#include <algorithm>
#include <limits>
#include <map>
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

const std::string& RetrievalIndex::uid(long index) const { return entries_.at(static_cast<std::size_t>(index)).uid; }

double RetrievalIndex::distance(const Points3& query, const PointIndex& query_index, std::size_t entry, bool clouds) const {
  const Entry& e = entries_[entry];
  return mean_nearest_distance(query, clouds ? *e.cloud : *e.surface) +
         mean_nearest_distance(clouds ? e.cloud_points : e.surface_points, query_index);
}

Points3 RetrievalIndex::query_surface(const Mesh& mesh) const {
  return sample_surface(mesh, options_.points, options_.seed + 7777777).leftCols<3>();
}

std::vector<double> RetrievalIndex::distances(const Points3& query, bool clouds) const {
  const PointIndex query_index(query);
  std::vector<double> distance(entries_.size());
  parallel_for(entries_.size(), options_.threads,
               [&](std::size_t i) { distance[i] = this->distance(query, query_index, i, clouds); });
  return distance;
}

std::vector<RetrievalMatch> RetrievalIndex::k_nearest_clouds(const Points3& query, int k, const std::string& except_uid,
                                                             const std::string& who) const {
  const std::vector<double> distance = distances(query, true);
  std::vector<RetrievalMatch> others;
  for (std::size_t i = 0; i < entries_.size(); ++i)
    if (except_uid.empty() || entries_[i].uid != except_uid) others.push_back({static_cast<long>(i), entries_[i].uid, distance[i]});
  MESHLM_CHECK(k >= 1 && static_cast<std::size_t>(k) <= others.size(),
               "retrieval: " << k << " neighbours asked of " << who << ", which has " << others.size()
                             << " other records to choose from");
  // Ties by index, so that the order does not depend on the sort.
  std::partial_sort(others.begin(), others.begin() + k, others.end(), [](const RetrievalMatch& a, const RetrievalMatch& b) {
    return a.distance != b.distance ? a.distance < b.distance : a.index < b.index;
  });
  others.resize(static_cast<std::size_t>(k));
  return others;
}

std::vector<RetrievalMatch> RetrievalIndex::nearest_other_clouds(long index, int k) const {
  MESHLM_CHECK(index >= 0 && index < size(), "retrieval: record " << index << " of " << size());
  const Entry& self = entries_[static_cast<std::size_t>(index)];
  // Leaving out its uid leaves out the record itself and any copy of it.
  return k_nearest_clouds(self.cloud_points, k, self.uid, "record '" + self.uid + "'");
}

std::vector<RetrievalMatch> RetrievalIndex::nearest_clouds(const PointCloud& cloud, int k, const std::string& except_uid) const {
  return k_nearest_clouds(first_points(cloud, options_.points), k, except_uid, except_uid.empty() ? "a cloud" : "'" + except_uid + "'");
}

RetrievalMatch RetrievalIndex::nearest(const Points3& query, bool clouds, const std::string& except_uid) const {
  const std::vector<double> distance = distances(query, clouds);
  RetrievalMatch best;
  best.distance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < distance.size(); ++i)
    if (distance[i] < best.distance && (except_uid.empty() || entries_[i].uid != except_uid)) {
      best.distance = distance[i];
      best.index = static_cast<long>(i);
    }
  MESHLM_CHECK(best.index >= 0, "retrieval: no training record other than '" << except_uid << "' to choose from");
  best.uid = entries_[static_cast<std::size_t>(best.index)].uid;
  return best;
}

RetrievalMatch RetrievalIndex::nearest_cloud(const PointCloud& cloud, const std::string& except_uid) const {
  return nearest(first_points(cloud, options_.points), true, except_uid);
}

double RetrievalIndex::mesh_distance(const Mesh& mesh, long index) const {
  MESHLM_CHECK(index >= 0 && index < size(), "retrieval: record " << index << " of " << size());
  const Points3 query = query_surface(mesh);
  return distance(query, PointIndex(query), static_cast<std::size_t>(index), false);
}

double RetrievalIndex::surface_distance(const Mesh& mesh, const Mesh& other) const {
  const Points3 query = query_surface(mesh);
  const Points3 samples = sample_surface(other, options_.points, options_.seed + 8888888).leftCols<3>();
  return mean_nearest_distance(query, PointIndex(samples)) + mean_nearest_distance(samples, PointIndex(query));
}

double RetrievalIndex::copy_floor(long index) const { return mesh_distance(mesh(index), index); }

RetrievalMatch RetrievalIndex::nearest_mesh(const Mesh& mesh) const { return nearest(query_surface(mesh), false); }

ReferenceNeighbours find_reference_neighbours(const std::string& train_h5, const std::vector<std::string>& held_out, int k,
                                              const RetrievalOptions& options, const std::string& queries_h5) {
  return find_reference_neighbours(RetrievalIndex(train_h5, options), train_h5, held_out, k, queries_h5);
}

ReferenceNeighbours find_reference_neighbours(const RetrievalIndex& index, const std::string& train_h5,
                                              const std::vector<std::string>& held_out, int k, const std::string& queries_h5) {
  std::map<std::string, std::string> held;  // uid -> its held-out file
  for (const std::string& h : held_out) {
    const DatasetReader reader(h);
    for (long i = 0; i < reader.size(); ++i) held.emplace(reader.read(i).uid, h);
  }
  for (long i = 0; i < index.size(); ++i) {
    auto it = held.find(index.uid(i));
    MESHLM_CHECK(it == held.end(), train_h5 << ": record " << i << " ('" << index.uid(i) << "') is also in the held-out split "
                                            << it->second << ": a held-out mesh would become a reference");
  }
  ReferenceNeighbours table;
  auto add = [&](const std::string& uid, const std::vector<RetrievalMatch>& matches) {
    ReferenceNeighbours::Row row;
    row.uid = uid;
    for (const RetrievalMatch& m : matches) {
      row.neighbours.push_back(m.uid);
      row.distances.push_back(m.distance);
    }
    table.rows.push_back(std::move(row));
  };
  if (queries_h5.empty()) {
    for (long i = 0; i < index.size(); ++i) add(index.uid(i), index.nearest_other_clouds(i, k));
    return table;
  }
  const DatasetReader queries(queries_h5);
  for (long i = 0; i < queries.size(); ++i) {
    const DatasetRecord r = queries.read(i);
    add(r.uid, index.nearest_clouds(r.points, k, r.uid));
  }
  return table;
}

}  // namespace meshlm
