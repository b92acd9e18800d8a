// Post-training data from the model's own best samples (issue 38, part 5:
// rejection-sampling fine-tuning). For each training-split cloud, N
// candidates are drawn and the one nearest the cloud kept (model/
// candidates.hpp); a kept mesh that is a triangle soup (a boundary-edge or
// near-miss share above a quantile of the real meshes') is dropped; the rest
// become records (the prompt's cloud, the kept mesh) written after the real
// meshes into one training file. Only training clouds are prompts: a record
// whose uid is in a held-out file is refused, never sampled.
#pragma once

#include <string>
#include <vector>

#include "data/mesh/mesh.hpp"
#include "model/sampling.hpp"

namespace meshlm {

// The most a kept mesh may have of each soup symptom (data/mesh/mesh_connectivity.hpp).
struct SoupLimits {
  double boundary_edges = 0, near_misses = 0;
};

// The `quantile` (0..1) of each share over `real` meshes.
SoupLimits soup_limits(const std::vector<Mesh>& real, int bins, double quantile);

// Why `mesh` is a soup under `limits` ("" when it is not).
std::string soup_reason(const Mesh& mesh, int bins, const SoupLimits& limits);

struct SelfSampleOptions {
  std::string checkpoint;         // the model that samples (a run folder, checkpoint folder or model file)
  std::string prompts;            // .h5 whose clouds are the prompts (training-split shapes)
  std::string real;               // .h5 of the real training meshes: copied first, and the soup quantiles' reference
  std::vector<std::string> held_out;  // .h5 files whose uids must never be prompts (the eval splits)
  std::string out;                // the mixed training file written
  double quantile = 0.95;         // soup limits: this quantile of the real meshes' shares
  long limit = 0;                 // prompts used (0: all), in file order
  int batch = 16;                 // decoder rows
  int points = 0;                 // encoder points (0: the run's train.points)
  int threads = 0;                // torch threads (0: torch's default, every core)
  SamplingOptions sampling;       // sampling.candidates: N per prompt
  bool progress = true;
};

struct SelfSampleSummary {
  long prompts = 0, no_mesh = 0, soups = 0, kept = 0, real = 0;
  SoupLimits limits;
  std::vector<std::string> kept_uids;  // the prompts whose sample was kept, as in the file ("<uid>~self")
};

// Writes `out` (atomically: nothing under that name until it is complete)
// and, beside it, `out` + ".tsv": a line per prompt with its uid, the
// verdict, the chosen candidate and every candidate's score (its surface's
// two-way Chamfer distance to the prompt's cloud), so that the kept
// samples' distances can be read against the real meshes'. Returns what it
// kept and dropped.
SelfSampleSummary run_self_sample(const SelfSampleOptions& options);

}  // namespace meshlm
