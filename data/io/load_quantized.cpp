#include "data/io/load_quantized.hpp"

#include "core/error.hpp"
#include "data/io/mesh_io.hpp"
#include "data/mesh/clean.hpp"
#include "data/mesh/quantize.hpp"

namespace meshlm {

QuantizedMesh quantize_and_clean(const Mesh& mesh, int bins, const std::string& source) {
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f)
    for (int c = 0; c < 3; ++c)
      MESHLM_CHECK(mesh.faces(f, c) >= 0 && mesh.faces(f, c) < mesh.vertices.rows(),
                   source << ": face " << f << " refers to vertex " << mesh.faces(f, c) << " of "
                          << mesh.vertices.rows());
  MESHLM_CHECK(mesh.faces.rows() > 0, source << ": no faces");
  QuantizedMesh q = clean(quantize(normalize_to_unit_box(mesh), bins));
  MESHLM_CHECK(q.faces.rows() > 0, source << ": no face left after cleaning (all degenerate at " << bins << " bins)");
  return q;
}

QuantizedMesh load_quantized(const std::string& path, int bins) {
  return quantize_and_clean(load_mesh(path), bins, path);
}

}  // namespace meshlm
