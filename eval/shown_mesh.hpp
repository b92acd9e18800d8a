// The training mesh eval shows beside a shape (the retrieval row) or to a
// model.reference model (its reference): as a generation would be emitted,
// quantized and cleaned, and with `eval --retrieval-fit stretch` stretched
// per axis toward the shape's input cloud (eval/stretch_fit.hpp); with
// stretch-snap, its vertices far from the cloud then moved onto it.
#pragma once

#include <cstdint>
#include <string>

#include "core/reference_pick.hpp"
#include "data/dataset.hpp"
#include "eval/retrieval.hpp"
#include "eval/snap_fit.hpp"
#include "eval/stretch_fit.hpp"

namespace meshlm {

struct ShownMesh {
  long index = -1;  // the training record
  std::string uid;  // its uid
  QuantizedMesh quantized;  // what a model.reference model reads (its tokens)
  Mesh mesh;                // the same dequantized: what is scored and drawn
  bool fitted = false;  // stretched to the cloud
  Eigen::Vector3d factors = Eigen::Vector3d::Ones();
};

struct ShowOptions {
  std::string fit = "none";  // kRetrievalFits (core/reference_pick.hpp)
  StretchFitOptions stretch;
  SnapFitOptions snap;  // "stretch-snap"
};

// What eval and generate fit with: their --retrieval-fit, its scale, the model's bins, the sampling seed.
inline ShowOptions show_options(const std::string& fit, double max_scale, int bins, std::uint64_t seed) {
  ShowOptions show;
  show.fit = fit;
  show.stretch.max_scale = max_scale;
  show.stretch.bins = bins;
  show.stretch.seed = seed;
  return show;
}

// Training record `record` of `index` shown for a shape whose stored cloud
// (the [-0.5, 0.5] frame) is `cloud`. A record that does not survive
// cleaning at these bins is shown as stored, unfitted, with no quantized
// form: it still is the lookup's answer, but no model can read it.
ShownMesh shown_mesh(const RetrievalIndex& index, long record, const PointCloud& cloud, const ShowOptions& options);

// A dataset of shown meshes, so that the loader can read them as references
// (perplexity with fitted references): record i is `meshes[i]` under
// `uids[i]`, its cloud sampled as `layout` says.
void write_shown_meshes(const std::string& path, const std::vector<ShownMesh>& meshes, const std::vector<std::string>& uids,
                        const DatasetLayout& layout);
// The uid of training mesh `train_uid` fitted for row `shape` of a split.
std::string fitted_uid(const std::string& train_uid, long shape);

// loader.reference_fit's files (`meshlm neighbours --retrieval-fit`): each
// row of `table` (a record of `queries_h5`) with its neighbours, training
// records of `index`, fitted to that record's stored cloud, written to
// `references_h5`; returns the table that names them there (same distances).
ReferenceNeighbours write_fitted_neighbours(const ReferenceNeighbours& table, const std::string& queries_h5, const RetrievalIndex& index,
                                            const ShowOptions& options, const std::string& references_h5, int threads);

}  // namespace meshlm
