#include "data/mesh/sort.hpp"

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "data/mesh/pack.hpp"

namespace meshlm {

AxisOrder parse_axis_order(const std::string& text) {
  MESHLM_CHECK(text.size() == 3, "axis order '" << text << "' must name x, y and z once each, e.g. 'zyx'");
  AxisOrder axes{};
  bool used[3] = {false, false, false};
  for (int i = 0; i < 3; ++i) {
    const char ch = text[i];
    MESHLM_CHECK(ch == 'x' || ch == 'y' || ch == 'z', "axis order '" << text << "': '" << ch << "' is not x, y or z");
    const int axis = ch - 'x';
    MESHLM_CHECK(!used[axis], "axis order '" << text << "' names '" << ch << "' twice");
    used[axis] = true;
    axes[i] = axis;
  }
  return axes;
}

QuantizedMesh sort_mesh(const QuantizedMesh& mesh, const AxisOrder& axes) {
  const Eigen::Index n = mesh.vertices.rows();
  MESHLM_CHECK(n < kPackLimit && mesh.bins <= kPackLimit, "sort_mesh: at most 2^21 vertices and bins, got " << n
                                                                  << " vertices and " << mesh.bins << " bins");
  // (key, index) pairs: ties cannot happen in a cleaned mesh, the index keeps
  // the order deterministic anyway.
  std::vector<std::pair<std::uint64_t, int>> keyed(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    keyed[i] = {pack3(mesh.vertices(i, axes[0]), mesh.vertices(i, axes[1]), mesh.vertices(i, axes[2])),
                static_cast<int>(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<int> rank(n);
  QuantizedMesh out;
  out.bins = mesh.bins;
  out.vertices.resize(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    rank[keyed[i].second] = static_cast<int>(i);
    out.vertices.row(i) = mesh.vertices.row(keyed[i].second);
  }
  std::vector<std::uint64_t> faces(mesh.faces.rows());
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    int v[3] = {rank[mesh.faces(f, 0)], rank[mesh.faces(f, 1)], rank[mesh.faces(f, 2)]};
    std::sort(v, v + 3);
    faces[f] = pack3(v[0], v[1], v[2]);
  }
  std::sort(faces.begin(), faces.end());
  out.faces.resize(mesh.faces.rows(), 3);
  for (std::size_t f = 0; f < faces.size(); ++f)
    out.faces.row(f) << unpack3(faces[f], 0), unpack3(faces[f], 1), unpack3(faces[f], 2);
  return out;
}

}  // namespace meshlm
