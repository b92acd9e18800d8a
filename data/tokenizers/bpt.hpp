// Block-wise indexing with patchified aggregation (BPT; Weng et al. 2024,
// arXiv 2411.07025), written from the paper's description.
//
// Block-wise indexing: the quantized grid is cut into cubes of S^3 cells
// (S = TokenizerOptions::bpt_block, 16 at 128 bins: 8^3 blocks). A vertex is
// an offset token (its cell inside its block), preceded by a block token only
// where its block differs from the vertex written before it.
//
// Patchified aggregation: faces are grouped into fans around a centre vertex.
// A patch is its centre, written with the centre offsets (a second range of
// offset tokens, which also marks that a patch starts), then the ring
// r0 r1 ... rk of the fan: faces (centre, r_i, r_i+1), each in its own
// orientation. A closed fan repeats r0 at its end. The next centre is the
// vertex with the most faces not yet written (ties: the previous ring's
// first, then the lowest in sort order); a centre's faces that do not form
// one fan (a non-manifold or inconsistently oriented neighbourhood) are
// several patches with the same centre. bench/bpt_choices measures these
// choices against the others.
//
// Token values: ring offsets 0..S^3-1 (offset = (ox * S + oy) * S + oz),
// centre offsets S^3..2S^3-1, blocks 2S^3..2S^3+K^3-1, K = blocks per axis,
// a block index (bx * K + by) * K + bz. Roles: 4 block, 5 centre, 6 ring
// vertex.
//
// Grammar: a block first (and later only a block other than the current
// one, never two in a row); a centre first; ring vertices unequal to their
// centre and to the ring vertex before them; a new centre, or the end, only
// after a ring of at least two vertices. Coordinates stay below `bins` (the
// last block of an axis may be partial).
#pragma once

#include <array>

#include "data/tokenizers/tokenizer.hpp"

namespace meshlm {

// The token layout for a number of bins and a block size, shared by the
// encoder, the decoder and the grammar.
struct BptLayout {
  int bins, block, blocks;  // blocks per axis = ceil(bins / block)
  BptLayout(int bins, int block_size);

  int offsets() const { return block * block * block; }
  int block_count() const { return blocks * blocks * blocks; }
  int first_centre_offset() const { return offsets(); }
  int first_block() const { return 2 * offsets(); }
  int alphabet_size() const { return 2 * offsets() + block_count(); }

  int block_of(const std::array<int, 3>& xyz) const {
    return ((xyz[0] / block) * blocks + xyz[1] / block) * blocks + xyz[2] / block;
  }
  int offset_of(const std::array<int, 3>& xyz) const {
    return ((xyz[0] % block) * block + xyz[1] % block) * block + xyz[2] % block;
  }
  // The vertex at `offset` inside block `b`; coordinates may reach past
  // bins - 1 in a partial last block (see valid()).
  std::array<int, 3> vertex(int b, int offset) const;
  bool valid(const std::array<int, 3>& xyz) const { return xyz[0] < bins && xyz[1] < bins && xyz[2] < bins; }
};

namespace bpt_role {
inline constexpr int kBlock = 4;
inline constexpr int kCentreOffset = 5;
inline constexpr int kOffset = 6;
}  // namespace bpt_role

}  // namespace meshlm
