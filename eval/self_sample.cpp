#include "eval/self_sample.hpp"

#include <algorithm>
#include <cstdio>
#include <set>
#include <sstream>

#include <ATen/Parallel.h>

#include "core/atomic_file.hpp"
#include "core/checkpoint_folder.hpp"
#include "core/error.hpp"
#include "core/statistics.hpp"
#include "data/dataset.hpp"
#include "data/io/load_quantized.hpp"
#include "data/mesh/mesh_connectivity.hpp"
#include "data/mesh/quantize.hpp"
#include "eval/evaluator.hpp"
#include "model/candidates.hpp"

namespace meshlm {

SoupLimits soup_limits(const std::vector<Mesh>& real, int bins, double quantile_level) {
  MESHLM_CHECK(!real.empty(), "soup limits: no real meshes to take them from");
  MESHLM_CHECK(quantile_level > 0 && quantile_level <= 1, "soup limits: quantile must lie in (0, 1], got " << quantile_level);
  std::vector<double> boundary, near;
  for (const Mesh& m : real) {
    boundary.push_back(boundary_edge_share(m.faces));
    near.push_back(near_miss_share(m, bins));
  }
  return {quantile(boundary, quantile_level), quantile(near, quantile_level)};
}

std::string soup_reason(const Mesh& mesh, int bins, const SoupLimits& limits) {
  const double b = boundary_edge_share(mesh.faces), n = near_miss_share(mesh, bins);
  if (!(b <= limits.boundary_edges))
    return "boundary edges " + std::to_string(b) + " above the limit " + std::to_string(limits.boundary_edges);
  if (!(n <= limits.near_misses))
    return "near misses " + std::to_string(n) + " above the limit " + std::to_string(limits.near_misses);
  return "";
}

namespace {

std::set<std::string> uids_of(const std::string& path) {
  const DatasetReader r(path);
  std::set<std::string> uids;
  for (long i = 0; i < r.size(); ++i) uids.insert(r.read(i).uid);
  return uids;
}

}  // namespace

SelfSampleSummary run_self_sample(const SelfSampleOptions& o) {
  MESHLM_CHECK(!o.prompts.empty() && !o.real.empty() && !o.out.empty(), "self-sample: --prompts, --real and --out are needed");
  MESHLM_CHECK(o.out != o.real && o.out != o.prompts, "self-sample: --out " << o.out << " would overwrite an input");
  const DatasetReader prompts(o.prompts), real(o.real);
  MESHLM_CHECK(prompts.layout() == real.layout(),
               "self-sample: " << o.prompts << " and " << o.real << " were prepared differently (points, occupancy): "
                               << "their records cannot share one file");
  // Held-out shapes are never prompts: checked for every prompt before any is sampled.
  std::set<std::string> held_out;
  for (const std::string& h : o.held_out) {
    const std::set<std::string> u = uids_of(h);
    held_out.insert(u.begin(), u.end());
  }
  const long count = o.limit > 0 ? std::min(o.limit, prompts.size()) : prompts.size();
  std::vector<DatasetRecord> records;
  for (long i = 0; i < count; ++i) {
    records.push_back(prompts.read(i));
    MESHLM_CHECK(!held_out.count(records.back().uid),
                 o.prompts << ": record " << i << " ('" << records.back().uid << "') is in a held-out file: "
                           << "held-out clouds are never sampled for training");
  }
  // One thread leaves the other cores to a training beside it (issue 38 part 5 ran both).
  if (o.threads > 0) at::set_num_threads(o.threads);
  MeshGenerator generator(resolve_model_file(o.checkpoint));
  const int bins = generator.config().bins;
  std::vector<Mesh> real_meshes;
  for (long i = 0; i < real.size(); ++i) {
    const DatasetRecord r = real.read(i);
    try {
      real_meshes.push_back(dequantize(quantize_and_clean(r.mesh, bins, r.uid)));
    } catch (const Error&) {
      // a mesh the model could not have emitted says nothing of its limits
    }
  }
  SelfSampleSummary s;
  s.limits = soup_limits(real_meshes, bins, o.quantile);
  s.real = real.size();
  require_trained_decoder(o.checkpoint);
  const int points = o.points > 0 ? o.points : training_points(o.checkpoint, kDefaultEncoderPoints);

  std::ostringstream table;
  table << "uid\tverdict\tchosen\tscores\n";
  table.precision(6);
  DatasetWriter out(o.out, real.layout());
  for (long i = 0; i < real.size(); ++i) out.append(real.read(i));
  const int n = o.sampling.candidates;
  const CandidateBatching batching = candidate_batching(o.batch, o.sampling);
  const long at_once = batching.inputs_per_call;  // decoded a batch per thread
  for (long first = 0; first < count; first += at_once) {
    const long m = std::min(at_once, count - first);
    std::vector<PointCloud> inputs;
    for (long i = first; i < first + m; ++i) inputs.push_back(encoder_points(records[static_cast<std::size_t>(i)].points, points));
    SamplingOptions sampling = o.sampling;
    sampling.seed = o.sampling.seed + static_cast<std::uint64_t>(first);
    const std::vector<CandidateSet> sets = generate_candidates(generator, inputs, std::vector<int>(inputs.size(), -1), sampling, n,
                                                               batching.rows_per_batch);
    for (long j = 0; j < m; ++j) {
      ++s.prompts;
      const CandidateSet& set = sets[static_cast<std::size_t>(j)];
      DatasetRecord r = records[static_cast<std::size_t>(first + j)];
      std::string verdict;
      if (set.chosen < 0) {
        ++s.no_mesh;
        verdict = "no candidate gave a mesh";
      } else {
        const Mesh kept = dequantize(*set.best().mesh);
        verdict = soup_reason(kept, bins, s.limits);
        if (!verdict.empty()) {
          ++s.soups;
        } else {
          ++s.kept;
          r.uid += "~self";
          r.source = "self-sample of " + o.checkpoint;
          r.mesh = kept;
          r.duplicates = 0;
          out.append(r);
          s.kept_uids.push_back(r.uid);
          verdict = "kept";
        }
      }
      if (o.progress) std::printf("[%ld/%ld] %s: %s\n", s.prompts, count, records[static_cast<std::size_t>(first + j)].uid.c_str(), verdict.c_str());
      table << records[static_cast<std::size_t>(first + j)].uid << '\t' << verdict << '\t' << set.chosen << '\t';
      for (std::size_t c = 0; c < set.scores.size(); ++c) table << (c ? "," : "") << set.scores[c];
      table << '\n';
    }
  }
  out.close();
  write_file_atomically(o.out + ".tsv", table.str());
  return s;
}

}  // namespace meshlm
