// edgebreaker on a folder of meshes: S_Ratio for each S reach, the labels
// the default writes, what the meshes hold that a closed oriented manifold
// does not (and what it costs), and round trips checked with orientation.
//   build/bench/edgebreaker_choices corpus/meshes [bins]
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <map>
#include <numeric>
#include <set>
#include <string>

#include "core/error.hpp"
#include "core/statistics.hpp"
#include "data/io/load_quantized.hpp"
#include "data/io/mesh_files.hpp"
#include "data/mesh/triangle_set.hpp"
#include "data/tokenizers/edgebreaker.hpp"

using namespace meshlm;

namespace {

// What makes a mesh other than a closed, consistently oriented manifold.
struct Shape {
  long boundary_edges = 0, non_manifold_edges = 0, flipped_edges = 0;
};

Shape shape_of(const QuantizedMesh& m) {
  std::map<std::pair<int, int>, int> directed;
  for (Eigen::Index f = 0; f < m.faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) ++directed[{static_cast<int>(m.faces(f, k)), static_cast<int>(m.faces(f, (k + 1) % 3))}];
  Shape s;
  for (const auto& [e, n] : directed) {
    if (e.first > e.second && directed.count({e.second, e.first})) continue;  // counted from the other side
    const auto twin = directed.find({e.second, e.first});
    const int both = n + (twin == directed.end() ? 0 : twin->second);
    if (both == 1) ++s.boundary_edges;
    if (both > 2) ++s.non_manifold_edges;
    if (both == 2 && n == 2) ++s.flipped_edges;  // two faces, same direction
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s MESH_FOLDER [bins]\n", argv[0]);
    return 2;
  }
  try {
    const int bins = argc > 2 ? std::stoi(argv[2]) : 128;
    std::vector<PathProblem> problems;
    const std::vector<std::string> files = collect_mesh_files({argv[1]}, &problems);
    const TokenizerOptions defaults;
    // (reach, block): the reach at the default block, then the block sizes.
    const std::vector<std::pair<int, int>> variants = {{4, 16}, {8, 16}, {16, 16}, {32, 16}, {64, 16}, {32, 8}, {32, 32}};
    std::vector<std::vector<double>> s_ratios(variants.size());
    std::vector<double> seconds(variants.size(), 0.0);
    std::vector<int> failures(variants.size(), 0);
    std::map<std::string, long> labels;
    long faces = 0, vertices = 0, vertex_tokens = 0, meshes_with_repeats = 0;
    Shape total;
    long meshes_not_manifold = 0;
    for (const std::string& file : files) {
      QuantizedMesh mesh;
      try {
        mesh = load_quantized(file, bins);
      } catch (const Error&) {
        continue;
      }
      const Shape s = shape_of(mesh);
      total.boundary_edges += s.boundary_edges;
      total.non_manifold_edges += s.non_manifold_edges;
      total.flipped_edges += s.flipped_edges;
      meshes_not_manifold += s.non_manifold_edges + s.flipped_edges > 0;
      const auto want = oriented_triangle_set(mesh);
      for (std::size_t r = 0; r < variants.size(); ++r) {
        TokenizerOptions o;
        o.bins = bins;
        o.edgebreaker_reach = variants[r].first;
        o.bpt_block = variants[r].second;
        const auto tok = make_tokenizer("edgebreaker", o);
        const auto t0 = std::chrono::steady_clock::now();
        const Encoded e = tok->encode(mesh);
        bool same = false;
        try {
          same = oriented_triangle_set(tok->decode(e.tokens)) == want;
        } catch (const DecodeError&) {
        }
        seconds[r] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        failures[r] += !same;
        s_ratios[r].push_back(static_cast<double>(e.tokens.size()) / (9.0 * static_cast<double>(mesh.faces.rows())));
        if (o.edgebreaker_reach != defaults.edgebreaker_reach || o.bpt_block != defaults.bpt_block) continue;
        const EdgebreakerLayout L(bins, o.bpt_block, o.edgebreaker_reach);
        long written = 0;
        for (std::size_t i = 0; i < e.tokens.size(); ++i) {
          const int t = e.tokens[i];
          const int role = e.roles[i];
          if (t < L.offsets()) {
            ++written;
            labels[role == edgebreaker_role::kFirstFaceVertex ? "first-face vertex" : "C"]++;
          } else if (t < L.restart()) {
            labels["block"]++;
          } else if (t == L.restart()) {
            labels["&"]++;
          } else if (t == L.boundary()) {
            labels["B"]++;
          } else if (t == L.end_label()) {
            labels["E"]++;
          } else if (t == L.forward(1)) {
            labels["R"]++;
          } else if (t == L.backward(1)) {
            labels["L"]++;
          } else {
            labels["S"]++;
          }
        }
        faces += mesh.faces.rows();
        vertices += mesh.vertices.rows();
        vertex_tokens += written;
        meshes_with_repeats += written > mesh.vertices.rows();
      }
    }
    const std::size_t meshes = s_ratios[0].size();
    std::printf("%zu meshes, %ld faces, %ld vertices, %d bins \n\n", meshes, faces, vertices, bins);
    std::printf("%-6s %-6s %9s %9s %9s %8s %9s\n", "reach", "block", "mean S_R", "med S_R", "rt err", "ms/mesh", "alphabet");
    for (std::size_t r = 0; r < variants.size(); ++r) {
      const double mean = std::accumulate(s_ratios[r].begin(), s_ratios[r].end(), 0.0) / std::max<std::size_t>(1, meshes);
      std::printf("%-6d %-6d %9.4f %9.4f %9d %8.4f %9d\n", variants[r].first, variants[r].second, mean, median(s_ratios[r]), failures[r],
                  1e3 * seconds[r] / std::max<std::size_t>(1, meshes),
                  EdgebreakerLayout(bins, variants[r].second, variants[r].first).alphabet_size());
    }
    std::printf("\ntokens of the default (reach %d, block %d), per face:\n", defaults.edgebreaker_reach, defaults.bpt_block);
    for (const auto& [name, n] : labels) std::printf("  %-18s %10ld  %.3f\n", name.c_str(), n, static_cast<double>(n) / std::max(1L, faces));
    std::printf("\nvertices written more than once: %ld of %ld writes (%.1f%%), in %ld meshes\n", vertex_tokens - vertices, vertex_tokens,
                100.0 * static_cast<double>(vertex_tokens - vertices) / std::max(1L, vertex_tokens), meshes_with_repeats);
    std::printf("boundary edges %ld, non-manifold edges %ld, edges whose two faces disagree in orientation %ld; "
                "meshes with either of the last two: %ld\n",
                total.boundary_edges, total.non_manifold_edges, total.flipped_edges, meshes_not_manifold);
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
