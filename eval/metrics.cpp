#include "eval/metrics.hpp"

#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "data/mesh/chamfer.hpp"
#include "data/mesh/point_index.hpp"

namespace meshlm {
namespace {

Points3 positions(const PointCloud& c) { return c.leftCols<3>(); }

Points3 rows_of(const PointCloud& c, const std::vector<Eigen::Index>& rows) {
  Points3 out(static_cast<Eigen::Index>(rows.size()), 3);
  for (std::size_t i = 0; i < rows.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = c.row(rows[i]).leftCols<3>();
  return out;
}

struct OneWay {
  double distance = 0, abs_cos = 0;
};

// Means over `from` of the distance to, and |cos| with, the nearest in `to`.
OneWay one_way(const PointCloud& from, const PointCloud& to, const PointIndex& to_index) {
  OneWay w;
  for (Eigen::Index i = 0; i < from.rows(); ++i) {
    const auto hit = to_index.nearest(from(i, 0), from(i, 1), from(i, 2));
    w.distance += hit.distance;
    w.abs_cos += std::abs(static_cast<double>(from.row(i).rightCols<3>().dot(to.row(hit.index).rightCols<3>())));
  }
  w.distance /= static_cast<double>(from.rows());
  w.abs_cos /= static_cast<double>(from.rows());
  return w;
}

}  // namespace

double MetricOptions::edge_radius() const { return edge_radius_100k * std::sqrt(100000.0 / samples); }

std::vector<Eigen::Index> edge_samples(const PointCloud& cloud, double radius, double cos_threshold) {
  const PointIndex index(positions(cloud));
  std::vector<Eigen::Index> out;
  for (Eigen::Index i = 0; i < cloud.rows(); ++i) {
    const auto n = cloud.row(i).rightCols<3>();
    const bool edge = index.any_within(cloud(i, 0), cloud(i, 1), cloud(i, 2), radius, [&](Eigen::Index j) {
      return std::abs(static_cast<double>(n.dot(cloud.row(j).rightCols<3>()))) < cos_threshold;
    });
    if (edge) out.push_back(i);
  }
  return out;
}

MeshMetrics compare_samples(const PointCloud& a, const PointCloud& b, const MetricOptions& o) {
  MESHLM_CHECK(a.rows() > 0 && b.rows() > 0, "metrics: a point set is empty");
  const PointIndex ia(positions(a)), ib(positions(b));
  const OneWay ab = one_way(a, b, ib), ba = one_way(b, a, ia);
  MeshMetrics m;
  m.cd_precision = ab.distance;
  m.cd_completeness = ba.distance;
  m.cd = ab.distance + ba.distance;
  m.nc = 0.5 * (ab.abs_cos + ba.abs_cos);
  const auto ea = edge_samples(a, o.edge_radius(), o.cos_threshold);
  const auto eb = edge_samples(b, o.edge_radius(), o.cos_threshold);
  m.edge_samples_a = static_cast<long>(ea.size());
  m.edge_samples_b = static_cast<long>(eb.size());
  if (ea.empty() && eb.empty()) {
    m.ecd = 0;  // neither has a sharp feature: nothing to disagree about
  } else if (ea.empty() || eb.empty()) {
    m.ecd = std::numeric_limits<double>::quiet_NaN();
  } else {
    const Points3 pa = rows_of(a, ea), pb = rows_of(b, eb);
    m.ecd = mean_nearest_distance(pa, PointIndex(pb)) + mean_nearest_distance(pb, PointIndex(pa));
  }
  return m;
}

MeshMetrics compare_meshes(const Mesh& generated, const Mesh& truth, const MetricOptions& o) {
  MESHLM_CHECK(generated.faces.rows() > 0, "metrics: the generated mesh has no faces");
  MESHLM_CHECK(truth.faces.rows() > 0, "metrics: the ground-truth mesh has no faces");
  return compare_samples(sample_surface(generated, o.samples, o.seed * 2 + 1), sample_surface(truth, o.samples, o.seed * 2 + 2), o);
}

MeshMetrics sampling_floor(const Mesh& truth, const MetricOptions& o) {
  MESHLM_CHECK(truth.faces.rows() > 0, "metrics: the ground-truth mesh has no faces");
  return compare_samples(sample_surface(truth, o.samples, o.seed * 2 + 2), sample_surface(truth, o.samples, o.seed * 2 + 3), o);
}

}  // namespace meshlm
