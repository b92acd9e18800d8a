// The corrupted copies model.reference trains on in a share of its steps
// (issue 41): the target itself with faces dropped, vertices jittered and a
// small rigid change, so that a reference is something to edit toward the
// point cloud, never a mesh to copy whole and never one to ignore.
#pragma once

#include <random>

#include "data/mesh/mesh.hpp"

namespace meshlm {

struct ReferenceCorruption {
  double drop_faces = 0.2;     // share of faces dropped (at least one face stays)
  double jitter = 0.01;        // std-dev of each vertex coordinate's noise (the mesh spans 1)
  double max_degrees = 15;     // rotation about the vertical axis, either way
  double max_shift = 0.05;     // per axis
  // Each axis stretched by a factor in [1 / (1 + max_scale), 1 + max_scale]
  // (log-uniform): a neighbour of the same kind differs from its target in
  // proportions, and a stretch keeps every coordinate's order, so the copy
  // keeps its tokens' structure and only its values must move toward the
  // cloud. 0: no draw, so that runs without it keep their streams.
  double max_scale = 0;
};

// `mesh` changed as above, drawn from `rng`; unused vertices stay (cleaning
// after quantization drops them).
Mesh corrupt_reference(const Mesh& mesh, std::mt19937_64& rng, const ReferenceCorruption& how = {});

}  // namespace meshlm
