#include "data/sort.hpp"

#include <algorithm>
#include <numeric>
#include <vector>

#include "data/error.hpp"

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
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    for (int axis : axes)
      if (mesh.vertices(a, axis) != mesh.vertices(b, axis)) return mesh.vertices(a, axis) < mesh.vertices(b, axis);
    return a < b;
  });
  std::vector<int> rank(n);
  QuantizedMesh out;
  out.bins = mesh.bins;
  out.vertices.resize(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    rank[order[i]] = static_cast<int>(i);
    out.vertices.row(i) = mesh.vertices.row(order[i]);
  }
  std::vector<std::array<int, 3>> faces(mesh.faces.rows());
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    faces[f] = {rank[mesh.faces(f, 0)], rank[mesh.faces(f, 1)], rank[mesh.faces(f, 2)]};
    std::sort(faces[f].begin(), faces[f].end());
  }
  std::sort(faces.begin(), faces.end());
  out.faces.resize(mesh.faces.rows(), 3);
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int c = 0; c < 3; ++c) out.faces(f, c) = faces[f][c];
  return out;
}

}  // namespace meshlm
