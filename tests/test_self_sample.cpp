// Rejection-sampling data (issue 38, part 5): the soup filter keeps and
// drops planted meshes as the limits say, and held-out clouds are never
// prompts.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "data/dataset.hpp"
#include "data/mesh/mesh_connectivity.hpp"
#include "eval/self_sample.hpp"
#include "tests/temp_dir.hpp"
#include "tests/tiny_run.hpp"
#include "trainer/trainer.hpp"

using namespace meshlm;
using test::TempDir;

namespace {

// A closed box of 12 faces on the 128-bin grid, or the same faces as a soup
// (every face its own three vertices), optionally with one corner written
// one bin off (a near miss).
Mesh box(bool soup, bool near_miss) {
  const double h = 32.0 / 128;
  Mesh m;
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  std::vector<Eigen::RowVector3d> corners;
  for (int i = 0; i < 8; ++i) corners.emplace_back(i & 1 ? h : -h, i & 2 ? h : -h, i & 4 ? h : -h);
  if (!soup) {
    m.vertices.resize(near_miss ? 9 : 8, 3);
    for (int i = 0; i < 8; ++i) m.vertices.row(i) = corners[static_cast<std::size_t>(i)];
    if (near_miss) m.vertices.row(8) = corners[0] + Eigen::RowVector3d(1.0 / 128, 0, 0);
    m.faces.resize(12, 3);
    for (int i = 0; i < 12; ++i) m.faces.row(i) << f[i][0], f[i][1], f[i][2];
    if (near_miss) m.faces(0, 0) = 8;  // face 0 uses the copy one bin away instead of corner 0
    return m;
  }
  m.vertices.resize(36, 3);
  m.faces.resize(12, 3);
  for (int i = 0; i < 12; ++i)
    for (int k = 0; k < 3; ++k) {
      m.vertices.row(3 * i + k) = corners[static_cast<std::size_t>(f[i][k])];
      m.faces(i, k) = 3 * i + k;
    }
  return m;
}

}  // namespace

TEST_CASE("soup filter: limits from the real meshes' quantiles keep connected meshes and drop planted soups",
          "[self-sample]") {
  const Mesh closed = box(false, false), soup = box(true, false), missed = box(false, true);
  CHECK(boundary_edge_share(closed.faces) == 0.0);
  CHECK(boundary_edge_share(soup.faces) == 1.0);
  CHECK(near_miss_share(missed, 128) > 0.0);
  // Real meshes: nineteen closed boxes and one with a near miss (whose face
  // through the copied corner also loses its shared edges): the 0.95
  // quantiles lie between the closed boxes' 0 and the near miss's shares.
  std::vector<Mesh> real(19, closed);
  real.push_back(missed);
  const SoupLimits limits = soup_limits(real, 128, 0.95);
  CHECK(limits.boundary_edges > 0.0);
  CHECK(limits.boundary_edges < boundary_edge_share(missed.faces));
  CHECK(limits.near_misses > 0.0);
  CHECK(limits.near_misses < near_miss_share(missed, 128));
  CHECK(soup_reason(closed, 128, limits).empty());
  CHECK_THAT(soup_reason(soup, 128, limits), Catch::Contains("boundary edges 1.0"));
  CHECK_THAT(soup_reason(missed, 128, limits), Catch::Contains("boundary edges"));
  // Each limit on its own: near misses alone drop the near miss, not the closed box.
  const SoupLimits near_only{1.0, 0.0};
  CHECK(soup_reason(closed, 128, near_only).empty());
  CHECK_THAT(soup_reason(missed, 128, near_only), Catch::Contains("near misses"));
  CHECK(soup_reason(soup, 128, near_only).empty() == (near_miss_share(soup, 128) <= 0.0));
  // At the 1.0 quantile the worst real mesh sets the limits: the near miss passes.
  CHECK(soup_reason(missed, 128, soup_limits(real, 128, 1.0)).empty());
  CHECK_THROWS_WITH(soup_limits({}, 128, 0.95), Catch::Contains("no real meshes"));
}

TEST_CASE("self-sample: held-out clouds are refused, the output holds the real meshes, then kept samples",
          "[self-sample]") {
  TempDir dir;
  test::trained_tiny_run(dir);
  SelfSampleOptions o;
  o.checkpoint = dir.path("run");
  o.real = dir.path("data/train.h5");
  o.held_out = {dir.path("data/eval.h5")};
  o.out = dir.path("mixed.h5");
  o.progress = false;
  o.sampling.candidates = 2;
  o.sampling.max_tokens = 60;
  o.quantile = 1.0;
  // Prompts that include a held-out shape: refused before anything is written.
  o.prompts = dir.path("data/eval.h5");
  CHECK_THROWS_WITH(run_self_sample(o), Catch::Contains("is in a held-out file"));
  CHECK_FALSE(std::filesystem::exists(o.out));
  // Training clouds: every record of the output is a real training mesh or a
  // kept sample of a training cloud; no held-out uid.
  o.prompts = dir.path("data/train.h5");
  const SelfSampleSummary s = run_self_sample(o);
  CHECK(s.prompts == DatasetReader(o.prompts).size());
  CHECK(s.kept + s.soups + s.no_mesh == s.prompts);
  const DatasetReader out(o.out), real(o.real), held_out(dir.path("data/eval.h5"));
  REQUIRE(out.size() == real.size() + s.kept);
  std::set<std::string> held;
  for (long i = 0; i < held_out.size(); ++i) held.insert(held_out.read(i).uid);
  for (long i = 0; i < out.size(); ++i) {
    const std::string uid = out.read(i).uid;
    INFO(uid);
    CHECK_FALSE(held.count(uid));
    CHECK_FALSE(held.count(uid.substr(0, uid.find("~self"))));
    if (i < real.size()) CHECK(uid == real.read(i).uid);
    else CHECK(uid.size() > 5);
  }
  // The table beside it: a line per prompt, in order, each kept uid kept,
  // as many scores as candidates.
  std::ifstream table(o.out + ".tsv");
  std::string line;
  REQUIRE(std::getline(table, line));
  CHECK(line == "uid\tverdict\tchosen\tscores");
  const DatasetReader prompts(o.prompts);
  long rows = 0, kept_rows = 0;
  while (std::getline(table, line)) {
    std::vector<std::string> fields;
    std::stringstream fs(line);
    for (std::string f; std::getline(fs, f, '\t');) fields.push_back(f);
    REQUIRE(fields.size() == 4);
    CHECK(fields[0] == prompts.read(rows).uid);
    CHECK(std::count(fields[3].begin(), fields[3].end(), ',') == o.sampling.candidates - 1);
    if (fields[1] == "kept") {
      ++kept_rows;
      CHECK(std::stoi(fields[2]) >= 0);
    }
    ++rows;
  }
  CHECK(rows == s.prompts);
  CHECK(kept_rows == s.kept);
  CHECK_THROWS_WITH([&] { SelfSampleOptions bad = o; bad.out = o.real; run_self_sample(bad); }(),
                    Catch::Contains("would overwrite an input"));
}
