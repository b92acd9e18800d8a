// A k-d tree over 3-D points (nanoflann): nearest neighbours for Chamfer
// distances and radius queries for the edge metrics.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <memory>

namespace meshlm {

using Points3 = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;

class PointIndex {
 public:
  // Keeps its own copy of the points.
  explicit PointIndex(Points3 points);
  ~PointIndex();
  PointIndex(const PointIndex&) = delete;
  PointIndex& operator=(const PointIndex&) = delete;

  struct Nearest {
    Eigen::Index index;
    double distance;  // L2, unsquared
  };
  Nearest nearest(float x, float y, float z) const;

  // True when some point within `radius` of (x, y, z) satisfies `accept`;
  // the search stops at the first one.
  bool any_within(float x, float y, float z, double radius, const std::function<bool(Eigen::Index)>& accept) const;

  Eigen::Index size() const;

 private:
  struct Tree;
  std::unique_ptr<Tree> tree_;
};

}  // namespace meshlm
