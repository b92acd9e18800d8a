// The training mesh eval shows beside a shape (the retrieval row) or to a
// model.reference model (its reference): as a generation would be emitted,
// quantized and cleaned, and with `eval --retrieval-fit stretch` stretched
// per axis toward the shape's input cloud (eval/stretch_fit.hpp).
#pragma once

#include <cstdint>
#include <string>

#include "core/reference_pick.hpp"
#include "data/dataset.hpp"
#include "eval/retrieval.hpp"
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
};

// Training record `record` of `index` shown for a shape whose stored cloud
// (the [-0.5, 0.5] frame) is `cloud`. A record that does not survive
// cleaning at these bins is shown as stored, unfitted, with no quantized
// form: it still is the lookup's answer, but no model can read it.
ShownMesh shown_mesh(const RetrievalIndex& index, long record, const PointCloud& cloud, const ShowOptions& options);

// A dataset of shown meshes, so that the loader can read them as references
// (perplexity with fitted references): record i is `meshes[i]` under the uid
// fitted_uid(meshes[i].uid, i), its cloud sampled as `layout` says.
void write_shown_meshes(const std::string& path, const std::vector<ShownMesh>& meshes, const DatasetLayout& layout);
std::string fitted_uid(const std::string& train_uid, long shape);

}  // namespace meshlm
