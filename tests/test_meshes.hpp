// Mesh builders and random mesh generators shared by the tests.
#pragma once

#include <algorithm>
#include <array>
#include <random>
#include <vector>

#include "data/mesh/clean.hpp"
#include "data/mesh/mesh.hpp"

namespace meshlm::test {

inline QuantizedMesh make_mesh(const std::vector<std::array<int, 3>>& v, const std::vector<std::array<int, 3>>& f,
                               int bins = 128) {
  return quantized_mesh_from_lists(v, f, bins);
}

// An open n x n grid of vertices `spacing` bins apart, height z(i, j), two
// triangles per cell (one hole: its border).
inline QuantizedMesh grid_mesh(int n, int spacing, int (*z)(int, int)) {
  std::vector<std::array<int, 3>> v, f;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) v.push_back({i * spacing, j * spacing, z(i, j)});
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i;
      f.push_back({a, a + 1, a + n + 1});
      f.push_back({a, a + n + 1, a + n});
    }
  return make_mesh(v, f);
}

// Random meshes of the shapes that stress strip walks: triangle soups, bumpy
// grids, fans, edges shared by many faces, and unions of disconnected pieces.
// Faces come shuffled with their vertex order rotated, as files store them.
class RandomMeshes {
 public:
  explicit RandomMeshes(unsigned seed, int bins = 128) : rng_(seed), bins_(bins) {}

  QuantizedMesh next() {
    std::vector<std::array<int, 3>> v;
    std::vector<std::array<int, 3>> f;
    const int pieces = uniform(1, 3);
    for (int p = 0; p < pieces; ++p) add_piece(uniform(0, 3), v, f);
    std::shuffle(f.begin(), f.end(), rng_);
    for (auto& face : f) std::rotate(face.begin(), face.begin() + uniform(0, 2), face.end());
    return clean(make_mesh(v, f, bins_));
  }

 private:
  int uniform(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  std::array<int, 3> point() { return {uniform(0, bins_ - 1), uniform(0, bins_ - 1), uniform(0, bins_ - 1)}; }

  void add_piece(int kind, std::vector<std::array<int, 3>>& v, std::vector<std::array<int, 3>>& f) {
    const int base = static_cast<int>(v.size());
    if (kind == 0) {  // triangle soup over a few shared points
      const int nv = uniform(3, 30), nf = uniform(1, 60);
      for (int i = 0; i < nv; ++i) v.push_back(point());
      for (int i = 0; i < nf; ++i) f.push_back({base + uniform(0, nv - 1), base + uniform(0, nv - 1), base + uniform(0, nv - 1)});
    } else if (kind == 1) {  // bumpy grid, random diagonals
      const int nx = uniform(2, 9), ny = uniform(2, 9);
      const int step = std::max(1, bins_ / (std::max(nx, ny) + 1));
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) v.push_back({std::min(i * step, bins_ - 1), std::min(j * step, bins_ - 1), uniform(0, bins_ - 1)});
      for (int j = 0; j + 1 < ny; ++j)
        for (int i = 0; i + 1 < nx; ++i) {
          const int a = base + j * nx + i, b = a + 1, c = a + nx, d = c + 1;
          if (uniform(0, 1)) {
            f.push_back({a, b, d});
            f.push_back({a, d, c});
          } else {
            f.push_back({a, b, c});
            f.push_back({b, d, c});
          }
        }
    } else if (kind == 2) {  // fan around a centre, open or closed
      const int n = uniform(3, 16);
      v.push_back(point());
      for (int i = 0; i < n; ++i) v.push_back(point());
      const bool closed = uniform(0, 1);
      for (int i = 0; i < n - (closed ? 0 : 1); ++i) f.push_back({base, base + 1 + i, base + 1 + (i + 1) % n});
    } else {  // one edge shared by several faces (non-manifold)
      const int n = uniform(2, 6);
      v.push_back(point());
      v.push_back(point());
      for (int i = 0; i < n; ++i) {
        v.push_back(point());
        f.push_back({base, base + 1, base + 2 + i});
      }
    }
  }

  std::mt19937 rng_;
  int bins_;
};

}  // namespace meshlm::test
