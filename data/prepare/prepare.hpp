// `meshlm prepare`: asset folders -> HDF5 datasets, as the paper's data
// section: clean, filter by counts, normalize, dedup, SDF check, sample points.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/config_reader.hpp"
#include "data/dataset.hpp"
#include "data/mesh/point_cloud.hpp"

namespace meshlm {

struct PrepareConfig {
  std::vector<std::string> inputs;
  std::string output = "prepared";
  std::string uid_list;  // optional file, one uid per line
  int min_faces = 40, max_faces = 1600;
  double min_vertex_ratio = 0.40, max_vertex_ratio = 0.70;
  bool sdf_enabled = true;
  int sdf_resolution = 128;  // the reference's octree_depth 7
  int sdf_samples = 4096;    // points per surface for the Chamfer check
  double sdf_threshold = 0.05;  // dev corpus: Chamfer 0.016 .. 0.045 (median 0.026) at 128^3
  int points = kDefaultStoredPoints;
  std::string points_source = "watertight";  // or "mesh"
  bool occupancy_enabled = true;
  OccupancySampling occupancy;
  double dedup_tolerance = 1e-3;
  int eval_size = 4000;  // capped at eval_max_fraction of the kept meshes
  // The cap keeps a large default eval_size from emptying a small corpus'
  // training split; a study that needs a held-out set of a given size on a
  // small corpus raises it (at most 0.5: training keeps the larger part).
  double eval_max_fraction = 0.2;
  std::uint64_t seed = 0;
  int workers = 0;  // 0: all cores
  int shard_index = 0, shard_count = 1;
  bool progress = true;

  // Reads the `data:` mapping (unknown keys are the caller's finish()).
  static PrepareConfig read(ConfigReader section);
  void validate() const;

  // Every setting of the `data:` mapping, once: f(section, key, value,
  // per_asset), section "" for the top level. per_asset: a change must redo
  // each asset's work (the resume journal's key); the others only decide what
  // happens to the results. A new setting goes here and nowhere else.
  template <typename Config, typename F>
  static void for_each_setting(Config& c, F&& f) {
    f("", "inputs", c.inputs, false);
    f("", "output", c.output, false);
    f("", "uid_list", c.uid_list, false);
    f("", "min_faces", c.min_faces, true);
    f("", "max_faces", c.max_faces, true);
    f("", "min_vertex_ratio", c.min_vertex_ratio, true);
    f("", "max_vertex_ratio", c.max_vertex_ratio, true);
    f("sdf", "enabled", c.sdf_enabled, true);
    f("sdf", "resolution", c.sdf_resolution, true);
    f("sdf", "samples", c.sdf_samples, true);
    f("sdf", "threshold", c.sdf_threshold, true);
    f("points", "count", c.points, true);
    f("points", "source", c.points_source, true);
    f("occupancy", "enabled", c.occupancy_enabled, true);
    f("occupancy", "uniform", c.occupancy.uniform, true);
    f("occupancy", "near", c.occupancy.near, true);
    f("occupancy", "near_sigma", c.occupancy.near_sigma, true);
    f("occupancy", "box", c.occupancy.box, true);
    f("occupancy", "resolution", c.occupancy.resolution, true);
    f("dedup", "tolerance", c.dedup_tolerance, false);
    f("", "eval_size", c.eval_size, false);
    f("", "eval_max_fraction", c.eval_max_fraction, false);
    f("", "seed", c.seed, true);
    f("", "workers", c.workers, false);
  }

  // The per-asset settings as text: results in `output`/work are reused only
  // under the same key.
  std::string asset_settings_key() const;
  // What the datasets written under these settings hold.
  DatasetLayout layout() const;
};

struct PrepareReport {
  long seen = 0, kept = 0;
  std::map<std::string, long> rejected;  // reason -> count
  std::vector<std::pair<std::string, std::string>> duplicates;
  std::vector<double> sdf_chamfer;       // of every asset that reached the check
  std::vector<std::string> outputs;      // dataset files written
  double seconds = 0;
  long train = 0, eval = 0;
};

// Runs the whole pipeline; with shard_count > 1 only this shard's assets and
// one shard file (merge them with merge_datasets). A rerun skips assets whose
// result is already in `output`/work. Writes `output`/report.json.
PrepareReport run_prepare(const PrepareConfig& config);

// Joins shard files: dedup across them, seeded split, train.h5 / eval.h5.
PrepareReport merge_datasets(const std::vector<std::string>& inputs, const std::string& output, int eval_size,
                             std::uint64_t seed, double dedup_tolerance, double eval_max_fraction = 0.2);

}  // namespace meshlm
