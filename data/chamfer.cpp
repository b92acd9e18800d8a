#include "data/chamfer.hpp"

#include <nanoflann.hpp>

#include <cmath>

#include "data/error.hpp"

namespace meshlm {
namespace {

struct Cloud {
  const Points3& p;
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(p.rows()); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return p(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(d)); }
  template <class B>
  bool kdtree_get_bbox(B&) const { return false; }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Cloud>, Cloud, 3>;

// Calls on_result(query index, nearest reference index, squared distance).
template <typename F>
void for_each_nearest(const Points3& reference, const Points3& query, F&& on_result) {
  Cloud cloud{reference};
  Tree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();
  for (Eigen::Index i = 0; i < query.rows(); ++i) {
    std::size_t index = 0;
    float dist2 = 0;
    nanoflann::KNNResultSet<float> result(1);
    result.init(&index, &dist2);
    const float q[3] = {query(i, 0), query(i, 1), query(i, 2)};
    tree.findNeighbors(result, q, nanoflann::SearchParams());
    on_result(i, index, dist2);
  }
}

double mean_nearest(const Points3& from, const Points3& to) {
  double sum = 0;
  for_each_nearest(to, from, [&](Eigen::Index, std::size_t, float d2) { sum += std::sqrt(static_cast<double>(d2)); });
  return sum / static_cast<double>(from.rows());
}

}  // namespace

double chamfer_distance(const Points3& a, const Points3& b) {
  MESHLM_CHECK(a.rows() > 0 && b.rows() > 0, "chamfer distance of an empty point set");
  return mean_nearest(a, b) + mean_nearest(b, a);
}

}  // namespace meshlm
