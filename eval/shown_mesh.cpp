#include "eval/shown_mesh.hpp"

#include <map>

#include "core/error.hpp"
#include "core/parallel_for.hpp"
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
  if (o.fit == "none") return s;
  StretchFit fit = fit_stretch(s.mesh, cloud, o.stretch, s.uid);
  s.quantized = std::move(fit.quantized);
  s.mesh = std::move(fit.mesh);
  s.factors = fit.factors;
  s.fitted = true;
  if (o.fit == "stretch-snap") {
    // Snapped vertices may merge when quantized; a mesh that loses every
    // face that way (quantize_and_clean refuses it) keeps its stretch alone.
    try {
      s.quantized = quantize_and_clean(snap_to_cloud(s.mesh, cloud, o.snap), o.stretch.bins, s.uid);
      s.mesh = dequantize(s.quantized);
    } catch (const Error&) {
    }
  }
  return s;
}

std::string fitted_uid(const std::string& train_uid, long shape) { return train_uid + "~" + std::to_string(shape); }

void write_shown_meshes(const std::string& path, const std::vector<ShownMesh>& meshes, const std::vector<std::string>& uids,
                        const DatasetLayout& layout) {
  MESHLM_CHECK(uids.size() == meshes.size(), path << ": " << uids.size() << " uids for " << meshes.size() << " meshes");
  DatasetLayout l = layout;
  l.has_occupancy = false;
  DatasetWriter out(path, l);
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    DatasetRecord r;
    r.uid = uids[i];
    r.source = "eval --retrieval-fit";
    // The loader quantizes and cleans it again: a mesh already in the unit
    // box at these bins comes back to the same bins.
    r.mesh = meshes[i].mesh;
    r.points = round_to_half(stored_cloud(r.mesh, r.uid, l.sampling));
    out.append(r);
  }
  out.close();
}

ReferenceNeighbours write_fitted_neighbours(const ReferenceNeighbours& table, const std::string& queries_h5, const RetrievalIndex& index,
                                            const ShowOptions& options, const std::string& references_h5, int threads) {
  const DatasetReader queries(queries_h5);
  std::map<std::string, long> query_at, train_at;
  std::vector<PointCloud> clouds;  // read here: the fits run on several threads, the HDF5 reads in one
  for (long i = 0; i < queries.size(); ++i) {
    DatasetRecord r = queries.read(i);
    query_at.emplace(r.uid, i);
    clouds.push_back(std::move(r.points));
  }
  for (long i = 0; i < index.size(); ++i) train_at.emplace(index.uid(i), i);
  struct Job {
    std::size_t row;
    long query, train;
  };
  std::vector<Job> jobs;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const auto q = query_at.find(table.rows[r].uid);
    MESHLM_CHECK(q != query_at.end(), queries_h5 << ": no record '" << table.rows[r].uid << "', which the neighbours table names");
    for (const std::string& n : table.rows[r].neighbours) {
      const auto t = train_at.find(n);
      MESHLM_CHECK(t != train_at.end(), "the neighbours of '" << table.rows[r].uid << "' name '" << n << "', not a training record");
      jobs.push_back({r, q->second, t->second});
    }
  }
  std::vector<ShownMesh> shown(jobs.size());
  std::vector<std::string> uids(jobs.size());
  parallel_for(jobs.size(), threads, [&](std::size_t j) {
    shown[j] = shown_mesh(index, jobs[j].train, clouds[static_cast<std::size_t>(jobs[j].query)], options);
    uids[j] = fitted_uid(shown[j].uid, static_cast<long>(jobs[j].row));
  });
  write_shown_meshes(references_h5, shown, uids, queries.layout());
  ReferenceNeighbours fitted = table;
  std::size_t j = 0;
  for (ReferenceNeighbours::Row& row : fitted.rows)
    for (std::string& n : row.neighbours) n = uids[j++];
  return fitted;
}

}  // namespace meshlm
