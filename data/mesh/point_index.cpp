#include "data/mesh/point_index.hpp"

#include <nanoflann.hpp>

#include <cmath>

#include "core/error.hpp"

namespace meshlm {
namespace {

struct Cloud {
  Points3 p;
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(p.rows()); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return p(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(d)); }
  template <class B>
  bool kdtree_get_bbox(B&) const { return false; }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Cloud>, Cloud, 3>;

// nanoflann result set that ends the search at the first accepted point.
struct FirstAccepted {
  float radius2;
  const std::function<bool(Eigen::Index)>& accept;
  bool found = false;
  void init() {}
  std::size_t size() const { return found ? 1 : 0; }
  bool full() const { return true; }
  float worstDist() const { return radius2; }
  bool addPoint(float dist2, std::size_t index) {
    if (dist2 < radius2 && accept(static_cast<Eigen::Index>(index))) found = true;
    return !found;
  }
};

}  // namespace

struct PointIndex::Tree {
  Cloud cloud;
  KdTree tree;
  explicit Tree(Points3 points) : cloud{std::move(points)}, tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {
    tree.buildIndex();
  }
};

PointIndex::PointIndex(Points3 points) {
  MESHLM_CHECK(points.rows() > 0, "point index over an empty point set");
  tree_ = std::make_unique<Tree>(std::move(points));
}

PointIndex::~PointIndex() = default;

Eigen::Index PointIndex::size() const { return tree_->cloud.p.rows(); }

PointIndex::Nearest PointIndex::nearest(float x, float y, float z) const {
  std::size_t index = 0;
  float dist2 = 0;
  nanoflann::KNNResultSet<float> result(1);
  result.init(&index, &dist2);
  const float q[3] = {x, y, z};
  tree_->tree.findNeighbors(result, q, nanoflann::SearchParams());
  return {static_cast<Eigen::Index>(index), std::sqrt(static_cast<double>(dist2))};
}

bool PointIndex::any_within(float x, float y, float z, double radius, const std::function<bool(Eigen::Index)>& accept) const {
  FirstAccepted result{static_cast<float>(radius * radius), accept};
  const float q[3] = {x, y, z};
  tree_->tree.findNeighbors(result, q, nanoflann::SearchParams());
  return result.found;
}

}  // namespace meshlm
