#include "data/prepare/prepare.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <random>
#include <set>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/fnv1a.hpp"
#include "core/parallel_for.hpp"
#include "core/statistics.hpp"
#include "data/dataset.hpp"
#include "data/io/mesh_files.hpp"
#include "data/io/mesh_io.hpp"
#include "data/mesh/chamfer.hpp"
#include "data/mesh/clean.hpp"
#include "data/mesh/point_cloud.hpp"
#include "data/mesh/quantize.hpp"
#include "data/mesh/surface_sampling.hpp"
#include "data/mesh/watertight.hpp"
#include "data/prepare/asset_result.hpp"
#include "data/prepare/dedup.hpp"

namespace meshlm {

namespace fs = std::filesystem;

PrepareConfig PrepareConfig::read(ConfigReader r) {
  PrepareConfig c;
  // One reader per section: a second child() of the same key would report
  // the first one's keys as unknown.
  std::map<std::string, ConfigReader> sections;
  for_each_setting(c, [&](const std::string& section, const char* key, auto& value, bool) {
    if (section.empty()) {
      value = r.get(key, value);
    } else {
      if (!sections.count(section)) sections.emplace(section, r.child(section));
      value = sections.at(section).get(key, value);
    }
  });
  c.validate();
  return c;
}

DatasetLayout PrepareConfig::layout() const {
  DatasetLayout l;
  l.sampling.source = points_source;
  l.sampling.resolution = sdf_resolution;
  l.sampling.points = points;
  l.sampling.seed = seed;
  l.has_occupancy = occupancy_enabled;
  l.occupancy = occupancy;
  return l;
}

namespace {

void put_value(std::ostream& out, const std::vector<std::string>& v) {
  for (const auto& s : v) out << s << ';';
}
template <typename T>
void put_value(std::ostream& out, const T& v) {
  out << v;
}

}  // namespace

std::string PrepareConfig::asset_settings_key() const {
  std::ostringstream out;
  out.precision(17);
  out << "v4";  // v4: the watertight shell wound outward (its clouds' normals turned)
  for_each_setting(*this, [&](const std::string& section, const char* key, const auto& value, bool per_asset) {
    if (!per_asset) return;
    out << ' ' << (section.empty() ? "" : section + ".") << key << '=';
    put_value(out, value);
  });
  return out.str();
}

void PrepareConfig::validate() const {
  MESHLM_CHECK(min_faces >= 1 && max_faces >= min_faces, "data.min_faces / data.max_faces: need 1 <= min <= max, got "
                                                             << min_faces << ", " << max_faces);
  MESHLM_CHECK(min_vertex_ratio >= 0 && max_vertex_ratio >= min_vertex_ratio, "data.min/max_vertex_ratio out of order");
  MESHLM_CHECK(sdf_resolution >= 8 && sdf_resolution <= 1024, "data.sdf.resolution must be in [8, 1024]");
  MESHLM_CHECK(sdf_samples > 0 && points > 0, "data.sdf.samples and data.points.count must be positive");
  MESHLM_CHECK(points_source == "watertight" || points_source == "mesh",
               "data.points.source must be 'watertight' or 'mesh', got '" << points_source << "'");
  MESHLM_CHECK(!occupancy_enabled || (occupancy.uniform >= 0 && occupancy.near >= 0 && occupancy.count() > 0),
               "data.occupancy.uniform and .near must be non-negative and not both 0 (or data.occupancy.enabled: false)");
  MESHLM_CHECK(occupancy.resolution == 0 || (occupancy.resolution >= 8 && occupancy.resolution <= 1024),
               "data.occupancy.resolution must be 0 (data.sdf.resolution) or in [8, 1024]");
  MESHLM_CHECK(!occupancy_enabled || (occupancy.near_sigma >= 0 && occupancy.box > 0.5),
               "data.occupancy.near_sigma must be >= 0 and data.occupancy.box > 0.5 (the mesh fills [-0.5, 0.5])");
  MESHLM_CHECK(eval_size >= 0 && workers >= 0, "data.eval_size and data.workers must not be negative");
  MESHLM_CHECK(eval_max_fraction >= 0 && eval_max_fraction <= 0.5,
               "data.eval_max_fraction must be in [0, 0.5], got " << eval_max_fraction);
  MESHLM_CHECK(shard_count >= 1 && shard_index >= 0 && shard_index < shard_count, "bad shard " << shard_index << "/" << shard_count);
}

namespace {

std::string uid_of(const std::string& path) { return fs::path(path).stem().string(); }

Points3 surface_points(const Mesh& m, int count, std::uint64_t seed) {
  return sample_surface(m, count, seed).leftCols<3>();
}

// One asset through every per-asset step.
AssetResult process_asset(const std::string& path, const PrepareConfig& c) {
  AssetResult r;
  r.uid = uid_of(path);
  r.source = path;
  Mesh mesh;
  try {
    mesh = load_mesh(path);
  } catch (const Error& e) {
    return r.reject("unreadable", e.what());
  }
  // Counts first: a 10-million-face file is refused before any heavy work.
  if (mesh.faces.rows() > 4L * c.max_faces) return r.reject("too_many_faces", std::to_string(mesh.faces.rows()) + " faces");
  mesh = clean(mesh);
  const long nf = mesh.faces.rows(), nv = mesh.vertices.rows();
  if (nf == 0) return r.reject("empty_after_cleaning", "no face left");
  if (nf < c.min_faces) return r.reject("too_few_faces", std::to_string(nf) + " faces");
  if (nf > c.max_faces) return r.reject("too_many_faces", std::to_string(nf) + " faces");
  const double ratio = static_cast<double>(nv) / static_cast<double>(nf);
  if (ratio < c.min_vertex_ratio || ratio > c.max_vertex_ratio)
    return r.reject("vertex_ratio", "vertices/faces = " + std::to_string(ratio));
  try {
    r.mesh = normalize_to_unit_box(mesh);
  } catch (const Error& e) {
    return r.reject("empty_after_cleaning", e.what());
  }
  const std::uint64_t seed = asset_seed(r.uid, c.seed);
  std::optional<WatertightVolume> volume;
  Mesh watertight;
  // Occupancy on its own grid needs no volume at the surface's resolution.
  const bool own_occupancy_grid = c.occupancy.resolution > 0 && c.occupancy.resolution != c.sdf_resolution;
  if (c.sdf_enabled || c.points_source == "watertight" || (c.occupancy_enabled && !own_occupancy_grid)) {
    try {
      volume.emplace(r.mesh, c.sdf_resolution);
      watertight = volume->surface();
    } catch (const Error& e) {
      return r.reject("sdf_failure", e.what());
    }
  }
  if (c.sdf_enabled) {
    r.sdf_chamfer = static_cast<float>(
        chamfer_distance(surface_points(watertight, c.sdf_samples, seed), surface_points(r.mesh, c.sdf_samples, seed + 1)));
    r.sdf_checked = true;
    if (r.sdf_chamfer > c.sdf_threshold) return r.reject("sdf_failure", "chamfer " + std::to_string(r.sdf_chamfer));
  }
  const DatasetLayout layout = c.layout();
  r.points = stored_cloud(r.mesh, r.uid, layout.sampling, &watertight);
  if (c.occupancy_enabled) {
    if (own_occupancy_grid) {
      // Labels (and the near queries around their boundary) from their own grid.
      const WatertightVolume coarse(r.mesh, c.occupancy.resolution);
      r.occupancy = sample_occupancy(coarse, coarse.surface(), r.uid, c.occupancy, c.seed);
    } else {
      r.occupancy = sample_occupancy(*volume, watertight, r.uid, c.occupancy, c.seed);
    }
  }
  r.kept = true;
  return r;
}

// An asset's journal file. Named by its uid and a hash of its path: two
// files with one stem (invalid_empty.ply and .stl) are two assets, and
// parallel workers writing one name raced on its temporary file.
std::string work_file(const std::string& output, const std::string& source) {
  char hash[17];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(Fnv1a().add(source).value()));
  return (fs::path(output) / "work" / (uid_of(source) + "-" + hash + ".result")).string();
}

std::set<std::string> read_uid_list(const std::string& path) {
  std::ifstream in(path);
  MESHLM_CHECK(in.good(), path << ": cannot open uid list");
  std::set<std::string> uids;
  std::string line;
  while (std::getline(in, line)) {
    line.erase(line.find_last_not_of(" \t\r") + 1);
    if (!line.empty()) uids.insert(line);
  }
  return uids;
}

void print_progress(long done, long total, double seconds) {
  const double rate = seconds > 0 ? done / seconds : 0;
  const long eta = rate > 0 ? static_cast<long>((total - done) / rate) : 0;
  std::fprintf(stderr, "\r[prepare] %ld/%ld (%.1f%%)  %.1f assets/s  ETA %ld:%02ld   ", done, total,
               total ? 100.0 * done / total : 100.0, rate, eta / 60, eta % 60);
  std::fflush(stderr);
}

nlohmann::json sdf_stats(std::vector<double> v) {
  nlohmann::json j;
  j["count"] = v.size();
  if (v.empty()) return j;
  std::sort(v.begin(), v.end());
  auto q = [&](double p) { return quantile_of_sorted(v, p); };
  j["min"] = v.front();
  j["median"] = q(0.5);
  j["mean"] = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  j["p90"] = q(0.9);
  j["p99"] = q(0.99);
  j["max"] = v.back();
  return j;
}

// Takes the list of rejected assets to move it into the report (at 20000
// rejected inputs a copy was 7 MB more at the peak).
void write_report(const std::string& dir, const PrepareReport& r, nlohmann::ordered_json rejected_assets) {
  nlohmann::ordered_json j;
  j["seen"] = r.seen;
  j["kept"] = r.kept;
  j["train"] = r.train;
  j["eval"] = r.eval;
  j["rejected"] = r.rejected;
  j["duplicates"] = r.duplicates;
  j["sdf_chamfer"] = sdf_stats(r.sdf_chamfer);
  j["outputs"] = r.outputs;
  j["seconds"] = r.seconds;
  j["rejected_assets"] = std::move(rejected_assets);
  const std::string path = (fs::path(dir) / "report.json").string();
  write_file_atomically(path, j.dump(2) + "\n");
}

// Dedup, split and write: shared by prepare and merge-datasets. Records are
// loaded one at a time by `load(i)` as they are written, so memory stays flat
// however many there are.
void assemble(std::vector<DedupEntry> entries, const std::function<DatasetRecord(int)>& load,
              const std::string& output, int eval_size, double eval_max_fraction, std::uint64_t seed, double tolerance,
              const DatasetLayout& layout, PrepareReport* report) {
  std::vector<int> by_uid(entries.size());
  std::iota(by_uid.begin(), by_uid.end(), 0);
  std::stable_sort(by_uid.begin(), by_uid.end(), [&](int a, int b) { return entries[a].uid < entries[b].uid; });
  std::vector<DedupEntry> items;
  items.reserve(entries.size());
  for (int i : by_uid) items.push_back(std::move(entries[i]));
  const DedupResult dedup = find_duplicates(items, tolerance, [&](int i) { return load(by_uid[i]).mesh; });
  std::vector<int> kept, duplicates(items.size(), 0);
  for (int i = 0; i < static_cast<int>(items.size()); ++i) {
    if (dedup.group[i] == i) kept.push_back(i);
    else ++duplicates[dedup.group[i]];
  }
  report->duplicates.insert(report->duplicates.end(), dedup.pairs.begin(), dedup.pairs.end());
  report->rejected["duplicate"] += static_cast<long>(dedup.pairs.size());
  std::mt19937_64 rng(seed);
  std::vector<int> order = kept;
  std::shuffle(order.begin(), order.end(), rng);
  const std::size_t n_eval = std::min<std::size_t>(
      eval_size, static_cast<std::size_t>(std::floor(eval_max_fraction * static_cast<double>(order.size()) + 1e-9)));
  std::set<int> eval(order.begin(), order.begin() + static_cast<long>(n_eval));
  DatasetWriter train((fs::path(output) / "train.h5").string(), layout), val((fs::path(output) / "eval.h5").string(), layout);
  for (int i : kept) {
    DatasetRecord record = load(by_uid[i]);
    record.duplicates += duplicates[i];  // merge-datasets keeps the counts its inputs carry
    (eval.count(i) ? val : train).append(record);
  }
  report->train = train.size();
  report->eval = val.size();
  train.close();
  val.close();
  report->kept = static_cast<long>(kept.size());
  report->outputs = {(fs::path(output) / "train.h5").string(), (fs::path(output) / "eval.h5").string()};
}

// What prepare keeps of an asset between processing it and writing it: its
// names and a few numbers, under a kilobyte (docs/data.md, "Memory and time
// at scale"); its arrays wait in its work file.
struct AssetSummary {
  std::string source, reason, detail;
  bool kept = false, sdf_checked = false;
  float sdf_chamfer = -1;
  DedupEntry dedup;  // its uid also for rejected assets
};

DatasetRecord load_record(const AssetSummary& s, const std::string& output) {
  AssetResult r;
  const std::string work = work_file(output, s.source);
  MESHLM_CHECK(read_asset_result(work, &r) && r.source == s.source && r.kept,
               work << ": the result for " << s.source
                      << " cannot be read back (removed or changed while prepare ran); run prepare again");
  return {r.uid, r.source, std::move(r.mesh), std::move(r.points), r.sdf_checked ? r.sdf_chamfer : -1.0f, 0,
          std::move(r.occupancy)};
}

}  // namespace

PrepareReport run_prepare(const PrepareConfig& c) {
  c.validate();
  MESHLM_CHECK(!c.inputs.empty(), "prepare: no input folder (data.inputs or --input)");
  const auto t0 = std::chrono::steady_clock::now();
  std::error_code ec;
  fs::create_directories(fs::path(c.output) / "work", ec);
  MESHLM_CHECK(!ec, c.output << ": cannot create the output folder: " << ec.message());
  {
    const std::string probe = (fs::path(c.output) / ".write-test").string();
    std::ofstream(probe) << "x";
    MESHLM_CHECK(fs::exists(probe), c.output << ": output folder is not writable");
    fs::remove(probe, ec);
  }
  // Results in work/ are reused only if made with the same per-asset settings.
  {
    const std::string settings = c.asset_settings_key();
    const fs::path stamp = fs::path(c.output) / "work" / "settings.txt";
    std::string previous;
    std::getline(std::ifstream(stamp) >> std::ws, previous);
    if (previous != settings) {
      for (const auto& e : fs::directory_iterator(fs::path(c.output) / "work")) fs::remove(e.path(), ec);
      write_file_atomically(stamp, settings + "\n");
    }
  }
  std::vector<PathProblem> problems;
  std::vector<std::string> files = collect_mesh_files(c.inputs, &problems);
  for (const auto& p : problems) MESHLM_FAIL(p.path << ": " << p.reason);
  if (!c.uid_list.empty()) {
    const std::set<std::string> allowed = read_uid_list(c.uid_list);
    files.erase(std::remove_if(files.begin(), files.end(), [&](const std::string& f) { return !allowed.count(uid_of(f)); }),
                files.end());
  }
  std::vector<std::string> mine;
  for (std::size_t i = 0; i < files.size(); ++i)
    if (static_cast<int>(i % c.shard_count) == c.shard_index) mine.push_back(std::move(files[i]));
  files = {};

  std::vector<AssetSummary> results(mine.size());
  std::atomic<long> done{0};
  std::mutex progress_mutex;
  parallel_for(mine.size(), c.workers, [&](std::size_t i) {
    const std::string work = work_file(c.output, mine[i]);
    // Resume: a result written by an earlier run (atomically) is reused.
    AssetResult r;
    if (!read_asset_result(work, &r) || r.source != mine[i]) {
      r = process_asset(mine[i], c);
      write_asset_result(work, r);
    }
    AssetSummary& s = results[i];
    s = {r.source, r.reason, r.detail, r.kept, r.sdf_checked, r.sdf_chamfer, {r.uid, 0, 0, 0}};
    if (r.kept) s.dedup = dedup_entry(r.uid, r.mesh);
    const long d = ++done;
    if (c.progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      print_progress(d, static_cast<long>(mine.size()), std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
  });
  if (c.progress) std::fprintf(stderr, "\n");

  PrepareReport report;
  report.seen = static_cast<long>(mine.size());
  nlohmann::ordered_json rejected_assets = nlohmann::ordered_json::array();
  std::vector<const AssetSummary*> kept;
  for (const auto& r : results) {
    if (r.sdf_checked) report.sdf_chamfer.push_back(r.sdf_chamfer);
    if (!r.kept) {
      ++report.rejected[r.reason];
      rejected_assets.push_back({{"uid", r.dedup.uid}, {"source", r.source}, {"reason", r.reason}, {"detail", r.detail}});
      continue;
    }
    kept.push_back(&r);
  }
  if (c.shard_count > 1) {
    const std::string name = "shard-" + std::to_string(c.shard_index) + "-of-" + std::to_string(c.shard_count) + ".h5";
    DatasetWriter shard((fs::path(c.output) / name).string(), c.layout());
    for (const AssetSummary* r : kept) shard.append(load_record(*r, c.output));
    shard.close();
    report.kept = static_cast<long>(kept.size());
    report.outputs = {(fs::path(c.output) / name).string()};
  } else {
    std::vector<DedupEntry> entries;
    for (const AssetSummary* r : kept) entries.push_back(r->dedup);
    assemble(std::move(entries), [&](int i) { return load_record(*kept[i], c.output); }, c.output, c.eval_size, c.eval_max_fraction, c.seed,
             c.dedup_tolerance, c.layout(), &report);
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_report(c.output, report, std::move(rejected_assets));
  return report;
}

PrepareReport merge_datasets(const std::vector<std::string>& inputs, const std::string& output, int eval_size,
                             std::uint64_t seed, double dedup_tolerance, double eval_max_fraction) {
  const auto t0 = std::chrono::steady_clock::now();
  MESHLM_CHECK(!inputs.empty(), "merge-datasets: no input files");
  std::error_code ec;
  fs::create_directories(output, ec);
  MESHLM_CHECK(!ec, output << ": cannot create the output folder: " << ec.message());
  std::vector<std::unique_ptr<DatasetReader>> readers;
  std::vector<std::pair<int, long>> where;  // (reader, record) of each entry
  std::vector<DedupEntry> entries;
  PrepareReport report;
  std::optional<DatasetLayout> layout;
  for (const auto& path : inputs) {
    readers.push_back(std::make_unique<DatasetReader>(path));
    const DatasetReader& reader = *readers.back();
    MESHLM_CHECK(!layout || reader.layout() == *layout,
                 path << ": made with other sampling settings than " << inputs.front() << " (points "
                      << reader.points_per_mesh() << " vs " << layout->sampling.points << ", occupancy queries "
                      << reader.layout().occupancy_per_mesh() << " vs " << layout->occupancy_per_mesh() << ")");
    layout = reader.layout();
    for (long i = 0; i < reader.size(); ++i) {
      const DatasetRecord r = reader.read(i);
      if (r.sdf_chamfer >= 0) report.sdf_chamfer.push_back(r.sdf_chamfer);
      entries.push_back(dedup_entry(r.uid, r.mesh));
      where.emplace_back(static_cast<int>(readers.size()) - 1, i);
    }
  }
  report.seen = static_cast<long>(entries.size());
  MESHLM_CHECK(eval_max_fraction >= 0 && eval_max_fraction <= 0.5, "merge-datasets: eval_max_fraction must be in [0, 0.5]");
  assemble(std::move(entries), [&](int i) { return readers[where[i].first]->read(where[i].second); }, output, eval_size,
           eval_max_fraction, seed, dedup_tolerance, *layout, &report);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_report(output, report, nlohmann::ordered_json::array());
  return report;
}

}  // namespace meshlm
