// Turning strips into tokens and back, shared by amt, amt_swap and polygen_amt.
#pragma once

#include <vector>

#include "data/tokenizers/adjacent_strips.hpp"
#include "data/tokenizers/mesh_builder.hpp"
#include "data/tokenizers/tokenizer.hpp"

namespace meshlm {

// Role ids of the strip methods (the reference's face_ids for amt).
namespace role {
inline constexpr int kRestart = 3;      // '&'
inline constexpr int kStartX = 4;       // 4, 5, 6: coordinates of a strip's first three vertices
inline constexpr int kAddedX = 7;       // 7, 8, 9: coordinates of a vertex that adds one face
inline constexpr int kSwap = 10;        // amt_swap's '$'
}  // namespace role

// Follows a strip vertex by vertex and emits its faces: the first three
// vertices form the starting face; then each vertex d adds (b, c, d), or
// (a, c, d) when it follows a swap, where (a, b, c) is the current face.
class StripFaces {
 public:
  void add(int vertex, bool swap, MeshBuilder& builder);
  void restart() { count_ = 0; }
  int count() const { return count_; }

 private:
  int count_ = 0;
  int a_ = -1, b_ = -1, c_ = -1;
};

// '&' between strips (none at the end), each vertex as 3 coordinate tokens,
// a swap step preceded by `swap_token`.
Encoded encode_coordinate_strips(const QuantizedMesh& sorted, const std::vector<Strip>& strips, int restart_token,
                                 int swap_token);

// The inverse of encode_coordinate_strips; `swap_token` < 0 means the
// grammar has no swap. Throws DecodeError at the first violation.
QuantizedMesh decode_coordinate_strips(const std::vector<int>& tokens, int bins, int restart_token, int swap_token);

// The grammar of encode_coordinate_strips, for masking while generating: a
// strip's first three vertices ascend in sort order, each strip starts at a
// vertex not before the previous strip's start, '&' (and '$') only between
// whole vertices once a strip has a face, nothing after '$' but a vertex,
// and the end only where a '&' could stand. `swap_token` < 0: no swap.
std::unique_ptr<GrammarState> coordinate_strip_grammar(const TokenizerOptions& options, int restart_token, int swap_token);

}  // namespace meshlm
