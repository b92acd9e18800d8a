#include "eval/shown_mesh.hpp"

#include "core/error.hpp"
#include "data/io/load_quantized.hpp"
#include "data/mesh/quantize.hpp"
#include "data/mesh/surface_sampling.hpp"

namespace meshlm {

ShownMesh shown_mesh(const RetrievalIndex& index, long record, const PointCloud& cloud, const ShowOptions& o) {
  MESHLM_CHECK(is_retrieval_fit(o.fit), "eval: --retrieval-fit must be " << kRetrievalFits << ", got '" << o.fit << "'");
  ShownMesh s;
  s.index = record;
  s.uid = index.uid(record);
  try {
    s.quantized = quantize_and_clean(index.mesh(record), o.stretch.bins, s.uid);
    s.mesh = dequantize(s.quantized);
  } catch (const Error&) {
    s.mesh = index.mesh(record);
    return s;
  }
  if (o.fit == "stretch") {
    StretchFit fit = fit_stretch(s.mesh, cloud, o.stretch, s.uid);
    s.quantized = std::move(fit.quantized);
    s.mesh = std::move(fit.mesh);
    s.factors = fit.factors;
    s.fitted = true;
  }
  return s;
}

std::string fitted_uid(const std::string& train_uid, long shape) { return train_uid + "~" + std::to_string(shape); }

void write_shown_meshes(const std::string& path, const std::vector<ShownMesh>& meshes, const DatasetLayout& layout) {
  DatasetLayout l = layout;
  l.has_occupancy = false;
  DatasetWriter out(path, l);
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    DatasetRecord r;
    r.uid = fitted_uid(meshes[i].uid, static_cast<long>(i));
    r.source = "eval --retrieval-fit";
    // The loader quantizes and cleans it again: a mesh already in the unit
    // box at these bins comes back to the same bins.
    r.mesh = meshes[i].mesh;
    r.points = round_to_half(stored_cloud(r.mesh, r.uid, l.sampling));
    out.append(r);
  }
  out.close();
}

}  // namespace meshlm
