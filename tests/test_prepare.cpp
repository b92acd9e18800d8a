// meshlm prepare on generated assets with known answers, the dataset schema,
// resume, shards, and the loader.
#include <catch2/catch.hpp>

#include <H5Cpp.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/config_reader.hpp"
#include "core/error.hpp"
#include "data/dataset.hpp"
#include "data/io/mesh_io.hpp"
#include "data/loader.hpp"
#include "data/mesh/watertight.hpp"
#include "data/prepare/prepare.hpp"
#include "tests/fill_disk.hpp"
#include "tests/temp_dir.hpp"
#include "tests/test_data.hpp"
#include "tests/test_assets.hpp"

using namespace meshlm;
using test::icosphere;
using test::TempDir;

namespace {


std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < in.size(); i += 3) {
    const unsigned n = (static_cast<unsigned char>(in[i]) << 16) | (i + 1 < in.size() ? static_cast<unsigned char>(in[i + 1]) << 8 : 0) |
                       (i + 2 < in.size() ? static_cast<unsigned char>(in[i + 2]) : 0);
    out += t[(n >> 18) & 63];
    out += t[(n >> 12) & 63];
    out += i + 1 < in.size() ? t[(n >> 6) & 63] : '=';
    out += i + 2 < in.size() ? t[n & 63] : '=';
  }
  return out;
}

// The mesh as a glTF scene: a parent node translated and scaled, a child
// holding the mesh, geometry in an embedded buffer.
std::string gltf_of(const Mesh& m) {
  std::string buffer;
  for (Eigen::Index i = 0; i < m.vertices.rows(); ++i)
    for (int c = 0; c < 3; ++c) {
      const float x = static_cast<float>(m.vertices(i, c));
      buffer.append(reinterpret_cast<const char*>(&x), 4);
    }
  const std::size_t index_offset = buffer.size();
  for (Eigen::Index f = 0; f < m.faces.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t k = static_cast<std::uint32_t>(m.faces(f, c));
      buffer.append(reinterpret_cast<const char*>(&k), 4);
    }
  nlohmann::json j = {
      {"asset", {{"version", "2.0"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"children", {1}}, {"translation", {5.0, -2.0, 1.0}}, {"scale", {3.0, 3.0, 3.0}}}, {{"mesh", 0}}}},
      {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}}},
      {"buffers", {{{"byteLength", buffer.size()}, {"uri", "data:application/octet-stream;base64," + base64(buffer)}}}},
      {"bufferViews", {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", index_offset}},
                       {{"buffer", 0}, {"byteOffset", index_offset}, {"byteLength", buffer.size() - index_offset}}}},
      {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", m.vertices.rows()}, {"type", "VEC3"},
                      {"min", {-1, -1, -1}}, {"max", {1, 1, 1}}},
                     {{"bufferView", 1}, {"componentType", 5125}, {"count", 3 * m.faces.rows()}, {"type", "SCALAR"}}}},
  };
  return j.dump();
}

PrepareConfig small_config(const std::string& input, const std::string& output) {
  PrepareConfig c;
  c.inputs = {input};
  c.output = output;
  c.sdf_resolution = 32;
  c.sdf_samples = 1024;
  c.sdf_threshold = 0.2;
  c.points = 256;
  c.eval_size = 1;
  c.progress = false;
  return c;
}

// A folder of assets with known fates.
void write_assets(const TempDir& dir) {
  dir.file("assets/sub/.keep", "");
  const Mesh sphere = icosphere();
  write_obj(dir.path("assets/sphere.obj"), sphere);
  Mesh moved = sphere;
  moved.vertices = (moved.vertices * 2.5).rowwise() + Eigen::RowVector3d(1, 2, 3);
  write_obj(dir.path("assets/sub/sphere_copy.obj"), moved);  // same geometry after normalization
  dir.file("assets/sphere_scene.gltf", gltf_of(sphere));      // same again, through node transforms
  Mesh squashed = sphere;
  squashed.vertices.col(1) *= 0.3;
  write_obj(dir.path("assets/squashed.obj"), squashed);       // a different shape: kept
  dir.file("assets/tetra.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  std::string soup;
  for (int i = 0; i < 50; ++i)
    soup += "v " + std::to_string(i) + " 0 0\nv " + std::to_string(i) + " 1 0\nv " + std::to_string(i) + ".5 0 1\n";
  for (int i = 0; i < 50; ++i)
    soup += "f " + std::to_string(3 * i + 1) + " " + std::to_string(3 * i + 2) + " " + std::to_string(3 * i + 3) + "\n";
  dir.file("assets/soup.obj", soup);                          // 150 vertices for 50 faces
  dir.file("assets/broken.obj", "v 0 0 0\nf 1 2 3\n");
  dir.file("assets/notamesh.ply", "hello");
}

nlohmann::json read_json(const std::string& path) { return nlohmann::json::parse(std::ifstream(path)); }

}  // namespace

TEST_CASE("glTF scenes load with node transforms applied", "[io][gltf]") {
  TempDir dir;
  const Mesh m = load_mesh(dir.file("s.gltf", gltf_of(icosphere())));
  CHECK(m.faces.rows() == 80);
  CHECK(m.vertices.colwise().maxCoeff()(0) == Approx(5 + 3.0).epsilon(1e-6));
  CHECK_THROWS_WITH(load_mesh(dir.file("bad.glb", "glTF\x02garbage")), Catch::Contains("bad.glb"));
}

TEST_CASE("the watertight surface of a closed mesh is close to it", "[sdf]") {
  const Mesh w = watertight_surface(icosphere(), 64);
  CHECK(w.faces.rows() > 100);
  // A shell at distance 2/64 in the [-0.95, 0.95] frame around a unit sphere.
  const double r = w.vertices.rowwise().norm().maxCoeff();
  CHECK(r == Approx(1 + (2.0 / 64) / 0.95).epsilon(0.05));
}

TEST_CASE("prepare: known fates, duplicates, report and dataset schema", "[prepare]") {
  TempDir dir;
  write_assets(dir);
  const PrepareReport r = run_prepare(small_config(dir.path("assets"), dir.path("out")));
  CHECK(r.seen == 8);
  CHECK(r.rejected.at("unreadable") == 2);
  CHECK(r.rejected.at("too_few_faces") == 1);
  CHECK(r.rejected.at("vertex_ratio") == 1);
  CHECK(r.rejected.at("duplicate") == 2);
  CHECK(r.kept == 2);
  REQUIRE(r.duplicates.size() == 2);
  // The smallest uid of the group is kept.
  CHECK(r.duplicates[0] == std::make_pair(std::string("sphere"), std::string("sphere_copy")));
  CHECK(r.duplicates[1] == std::make_pair(std::string("sphere"), std::string("sphere_scene")));
  const nlohmann::json report = read_json(dir.path("out/report.json"));
  CHECK(report["kept"] == 2);
  CHECK(report["sdf_chamfer"]["count"] == 4);
  CHECK(report["sdf_chamfer"]["max"].get<double>() < 0.2);

  long total = 0;
  for (const char* split : {"out/train.h5", "out/eval.h5"}) {
    DatasetReader reader(dir.path(split));
    CHECK(reader.points_per_mesh() == 256);
    for (long i = 0; i < reader.size(); ++i) {
      const DatasetRecord rec = reader.read(i);
      CHECK((rec.uid == "sphere" || rec.uid == "squashed"));
      CHECK(rec.mesh.faces.rows() == 80);
      CHECK(rec.mesh.vertices.cwiseAbs().maxCoeff() <= 0.5 + 1e-6);
      CHECK(rec.points.rows() == 256);
      CHECK(rec.sdf_chamfer > 0);
      if (rec.uid == "sphere") CHECK(rec.duplicates == 2);
    }
    total += reader.size();
  }
  CHECK(total == 2);
}

TEST_CASE("prepare: an SDF failure is rejected with its distance", "[prepare][sdf]") {
  TempDir dir;
  dir.file("a/.keep", "");
  write_obj(dir.path("a/sphere.obj"), icosphere());
  PrepareConfig c = small_config(dir.path("a"), dir.path("out"));
  c.sdf_threshold = 1e-4;
  const PrepareReport r = run_prepare(c);
  CHECK(r.rejected.at("sdf_failure") == 1);
  const nlohmann::json report = read_json(dir.path("out/report.json"));
  CHECK_THAT(report["rejected_assets"][0]["detail"].get<std::string>(), Catch::Contains("chamfer"));
}

TEST_CASE("prepare: a rerun reuses finished assets, shards merge to the same result", "[prepare][resume]") {
  TempDir dir;
  write_assets(dir);
  const PrepareConfig c = small_config(dir.path("assets"), dir.path("out"));
  const PrepareReport first = run_prepare(c);
  // Break a kept asset's file: the rerun must not read it again.
  dir.file("assets/squashed.obj", "garbage");
  const PrepareReport again = run_prepare(c);
  CHECK(again.kept == first.kept);
  CHECK(again.rejected == first.rejected);

  for (int shard = 0; shard < 2; ++shard) {
    PrepareConfig s = small_config(dir.path("assets"), dir.path("sharded"));
    s.inputs = {dir.path("assets")};
    write_assets(dir);
    s.shard_index = shard;
    s.shard_count = 2;
    run_prepare(s);
  }
  const PrepareReport merged = merge_datasets({dir.path("sharded/shard-0-of-2.h5"), dir.path("sharded/shard-1-of-2.h5")},
                                              dir.path("merged"), 1, 0, 1e-3);
  CHECK(merged.kept == 2);
  CHECK(merged.duplicates.size() == 2);
  CHECK(merged.eval == 0);  // a fifth of two meshes: none held out
  // A study that needs its held-out set raises the cap, up to half.
  const PrepareReport half = merge_datasets({dir.path("sharded/shard-0-of-2.h5"), dir.path("sharded/shard-1-of-2.h5")},
                                            dir.path("merged-half"), 1, 0, 1e-3, 0.5);
  CHECK(half.eval == 1);
  CHECK(half.train == 1);
  CHECK_THROWS_WITH(merge_datasets({dir.path("sharded/shard-0-of-2.h5")}, dir.path("merged-bad"), 1, 0, 1e-3, 0.6),
                    Catch::Contains("eval_max_fraction"));
}

namespace {

// Another valid value of the same type.
void perturb(std::vector<std::string>& v) { v.push_back("other"); }
void perturb(std::string& v) { v += "x"; }
void perturb(bool& v) { v = !v; }
void perturb(int& v) { v += 1; }
void perturb(std::uint64_t& v) { v += 1; }
void perturb(double& v) { v = v * 0.5 + 0.01; }

}  // namespace

TEST_CASE("prepare: the resume key changes with every per-asset setting and no other", "[prepare][resume]") {
  const PrepareConfig base;
  const std::string key = base.asset_settings_key();
  int index = 0, per_asset_count = 0;
  PrepareConfig::for_each_setting(base, [&](const std::string& section, const char* name, const auto&, bool per_asset) {
    PrepareConfig changed;
    int i = 0;
    PrepareConfig::for_each_setting(changed, [&](const std::string&, const char*, auto& value, bool) {
      if (i++ == index) perturb(value);
    });
    INFO("data." << (section.empty() ? "" : section + ".") << name);
    if (per_asset) {
      CHECK(changed.asset_settings_key() != key);
      ++per_asset_count;
    } else {
      CHECK(changed.asset_settings_key() == key);
    }
    ++index;
  });
  CHECK(per_asset_count >= 10);
  // The settings a user writes are the ones the key sees: read from YAML.
  const PrepareConfig read = PrepareConfig::read(ConfigReader::from_string("sdf: {resolution: 64}\npoints: {count: 100}", "t.yaml"));
  CHECK(read.sdf_resolution == 64);
  CHECK(read.points == 100);
  CHECK(read.asset_settings_key() != key);
}

TEST_CASE("prepare: a changed per-asset setting redoes the work, a changed split does not", "[prepare][resume]") {
  TempDir dir;
  write_assets(dir);
  PrepareConfig c = small_config(dir.path("assets"), dir.path("out"));
  const PrepareReport first = run_prepare(c);
  // A broken asset file is not read again while the key holds...
  dir.file("assets/squashed.obj", "garbage");
  c.eval_size = 0;
  CHECK(run_prepare(c).rejected == first.rejected);
  // ...and is read again once a per-asset setting changes.
  c.max_vertex_ratio += 0.001;
  CHECK(run_prepare(c).rejected.at("unreadable") == first.rejected.at("unreadable") + 1);
}

TEST_CASE("prepare and datasets: bad input gets clear errors", "[prepare][bad-input]") {
  TempDir dir;
  write_assets(dir);
  dir.file("file.txt", "x");
  CHECK_THROWS_WITH(run_prepare(small_config(dir.path("assets"), dir.path("file.txt/out"))), Catch::Contains("file.txt"));
  CHECK_THROWS_WITH(run_prepare(small_config(dir.path("missing"), dir.path("out"))), Catch::Contains("no such file"));
  CHECK_THROWS_WITH(DatasetReader(dir.path("nothing.h5")), Catch::Contains("no such dataset"));
  CHECK_THROWS_WITH(DatasetReader(dir.file("fake.h5", "not hdf5")), Catch::Contains("fake.h5"));
  PrepareConfig bad = small_config(dir.path("assets"), dir.path("out"));
  bad.points_source = "surface";
  CHECK_THROWS_WITH(run_prepare(bad), Catch::Contains("data.points.source"));
  bad = small_config(dir.path("assets"), dir.path("out"));
  bad.eval_max_fraction = 0.9;
  CHECK_THROWS_WITH(run_prepare(bad), Catch::Contains("data.eval_max_fraction"));
}

// The test assets prepared into one training split; returns its path.
static std::string prepared_train_split(TempDir& dir) {
  write_assets(dir);
  PrepareConfig c = small_config(dir.path("assets"), dir.path("out"));
  c.eval_size = 0;
  run_prepare(c);
  return dir.path("out/train.h5");
}

// A flipped byte inside a compressed chunk: deflate's checksum (adler32)
// catches it on read, and the reader names the record and the column.
TEST_CASE("a flipped byte in a dataset's points: reading that record names it", "[prepare][corrupt]") {
  TempDir dir;
  const std::string path = prepared_train_split(dir);
  REQUIRE(DatasetReader(path).size() >= 1);
  haddr_t address = 0;
  hsize_t bytes = 0;
  {
    H5::H5File file(path, H5F_ACC_RDONLY);
    const H5::DataSet points = file.openDataSet("points");
    hsize_t offset[3] = {0, 0, 0};
    unsigned mask = 0;
    REQUIRE(H5Dget_chunk_info_by_coord(points.getId(), offset, &mask, &address, &bytes) >= 0);
  }
  REQUIRE(bytes > 16);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(static_cast<std::streamoff>(address + bytes / 2));
    const char byte = static_cast<char>(f.get());
    f.seekp(static_cast<std::streamoff>(address + bytes / 2));
    f.put(static_cast<char>(byte ^ 0x04));
  }
  const DatasetReader reader(path);
  CHECK_THROWS_WITH(reader.read(0), Catch::Contains(path + ": cannot read record 0 (") && Catch::Contains("column 'points'") &&
                                        Catch::Contains("damaged"));
}

// Hidden: tests/run_or_skip.sh smallfs runs it with a small tmpfs at
// $MESHLM_SMALL_FS, which it fills.
TEST_CASE("prepare on a disk that fills up fails by name, the rerun after freeing space writes the same datasets", "[.][smallfs]") {
  const std::string small = test::small_fs();
  TempDir dir;
  write_assets(dir);
  const PrepareReport want = run_prepare(small_config(dir.path("assets"), dir.path("uninterrupted")));
  std::uintmax_t bytes = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir.path("uninterrupted")))
    if (e.is_regular_file()) bytes += std::max<std::uintmax_t>(4096, e.file_size());  // tmpfs counts pages
  const std::string out = small + "/out", filler = small + "/filler";
  test::fill_leaving(filler, bytes / 2);
  CHECK_THROWS_WITH(run_prepare(small_config(dir.path("assets"), out)), Catch::Contains(out) && Catch::Contains("MB free in"));
  CHECK_FALSE(std::filesystem::exists(out + "/train.h5"));
  std::filesystem::remove(filler);
  const PrepareReport got = run_prepare(small_config(dir.path("assets"), out));
  CHECK(got.kept == want.kept);
  CHECK(got.rejected == want.rejected);
  for (const char* split : {"train.h5", "eval.h5"}) {
    INFO(split);
    const DatasetReader a(dir.path("uninterrupted/") + split), b(out + "/" + split);
    REQUIRE(a.size() == b.size());
    for (long i = 0; i < a.size(); ++i) {
      const DatasetRecord x = a.read(i), y = b.read(i);
      CHECK(x.uid == y.uid);
      CHECK(x.mesh.vertices == y.mesh.vertices);
      CHECK(x.mesh.faces == y.mesh.faces);
      CHECK(x.points == y.points);
    }
  }
}

TEST_CASE("loader: augmentation stays in the box, deterministic, ranks disjoint", "[loader]") {
  TempDir dir;
  const std::string train = prepared_train_split(dir);
  LoaderConfig lc;
  lc.batch_size = 1;
  lc.max_seq_ratio = 1.0;
  Loader a(train, lc), b(train, lc);
  a.start_epoch(0);
  b.start_epoch(0);
  std::vector<Sample> x, y;
  std::set<std::string> seen;
  while (a.next(&x)) {
    REQUIRE(b.next(&y));
    CHECK(x[0].uid == y[0].uid);
    CHECK(x[0].encoded.tokens == y[0].encoded.tokens);
    for (int t : x[0].encoded.tokens) CHECK((t >= 0 && t <= 128));
    CHECK(x[0].points.leftCols<3>().cwiseAbs().maxCoeff() <= 1.0f);
    CHECK(make_tokenizer("amt")->decode(x[0].encoded.tokens).faces.rows() == x[0].faces);
    seen.insert(x[0].uid);
  }
  CHECK(seen.size() == 2);
  // Another epoch augments differently.
  Sample s0, s1;
  REQUIRE(a.make_sample(0, 0, &s0));
  REQUIRE(a.make_sample(0, 1, &s1));
  CHECK(s0.encoded.tokens != s1.encoded.tokens);
  // Two ranks split the data.
  lc.world_size = 2;
  std::set<std::string> by_rank[2];
  for (int rank = 0; rank < 2; ++rank) {
    lc.rank = rank;
    Loader l(train, lc);
    l.start_epoch(0);
    while (l.next(&x)) by_rank[rank].insert(x[0].uid);
  }
  CHECK(by_rank[0].size() == 1);
  CHECK(by_rank[1].size() == 1);
  CHECK(*by_rank[0].begin() != *by_rank[1].begin());
  // Token ratio filter: with a tiny limit every sample is dropped and counted.
  lc.world_size = 1;
  lc.rank = 0;
  lc.max_seq_ratio = 0.01;
  Loader strict(train, lc);
  strict.start_epoch(0);
  CHECK_FALSE(strict.next(&x));
  CHECK(strict.stats().dropped == 2);
}

namespace {

// Every input accounted for: kept, or rejected for one of prepare's reasons.
void check_prepare_accounts_for(const std::filesystem::path& corpus, long count, long eval_size, long min_kept) {
  TempDir dir;
  PrepareConfig c = small_config(corpus.string(), dir.path("out"));
  c.sdf_threshold = 0.2;
  c.eval_size = static_cast<int>(eval_size);
  c.eval_max_fraction = 0.5;
  const PrepareReport r = run_prepare(c);
  CHECK(r.seen == count);
  long rejected = 0;
  for (const auto& [reason, n] : r.rejected) {
    INFO(reason);
    CHECK((reason == "vertex_ratio" || reason == "duplicate" || reason == "sdf_failure" || reason == "too_few_faces" ||
           reason == "too_many_faces"));
    rejected += n;
  }
  CHECK(r.kept + rejected == count);
  CHECK(r.kept >= min_kept);
  CHECK(r.eval == eval_size);
}

}  // namespace

TEST_CASE("prepare on the dev sample (small grid)", "[prepare][conformance]") {
  check_prepare_accounts_for(test::dev_sample(), 20, 2, 8);
}

TEST_CASE("prepare on the whole dev corpus (small grid)", "[.shared][prepare][conformance]") {
  check_prepare_accounts_for(test::shared_dev_corpus(), 400, 20, 200);
}

TEST_CASE("loader and generation feed the encoder the same points", "[loader][points]") {
  TempDir dir;
  const std::string train = prepared_train_split(dir);
  LoaderConfig lc;  // samples made one by one: batch and order do not matter
  lc.augment = false;
  lc.max_seq_ratio = 1.0;
  Loader loader(train, lc);
  DatasetReader reader(train);
  const int count = 64;  // training's train.points: the first rows of the sample
  for (long i = 0; i < reader.size(); ++i) {
    Sample s;
    REQUIRE(loader.make_sample(i, 0, &s));
    const PointCloud stored = reader.read(i).points;
    REQUIRE(stored.rows() > count);
    const PointCloud fed = encoder_points(stored, count);
    REQUIRE(fed.rows() == count);
    CHECK((fed - s.points.topRows(count)).cwiseAbs().maxCoeff() < 1e-5f);
    // Normalizing the cut alone (what evaluation did) moves it measurably.
    const PointCloud cut_alone = normalize_for_encoder(stored.topRows(count));
    CHECK((cut_alone - fed).leftCols<3>().cwiseAbs().maxCoeff() > 1e-3f);
  }
}

TEST_CASE("loader: resample_points draws another subset each epoch, the same for a rerun", "[loader][points]") {
  TempDir dir;
  const std::string train = prepared_train_split(dir);
  LoaderConfig lc;
  lc.max_seq_ratio = 1.0;
  lc.augment = false;
  Loader fixed(train, lc);
  lc.resample_points = true;
  Loader resampled(train, lc), again(train, lc);
  Sample f, r0, r1, r0_again;
  REQUIRE(fixed.make_sample(0, 0, &f));
  REQUIRE(resampled.make_sample(0, 0, &r0));
  REQUIRE(resampled.make_sample(0, 1, &r1));
  REQUIRE(again.make_sample(0, 0, &r0_again));
  const int count = 64;
  CHECK(r0.points == r0_again.points);  // seeded: a rerun sees the same points
  CHECK(r0.points.topRows(count) != r1.points.topRows(count));
  CHECK(r0.points.topRows(count) != f.points.topRows(count));
  CHECK(r0.encoded.tokens == f.encoded.tokens);  // the mesh side is untouched
  // A reordering of the same cloud: same rows, once each.
  auto sorted_rows = [](const PointCloud& p) {
    std::vector<std::vector<float>> rows;
    for (Eigen::Index i = 0; i < p.rows(); ++i) rows.push_back({p(i, 0), p(i, 1), p(i, 2), p(i, 3), p(i, 4), p(i, 5)});
    std::sort(rows.begin(), rows.end());
    return rows;
  };
  CHECK(sorted_rows(r0.points) == sorted_rows(f.points));
}
