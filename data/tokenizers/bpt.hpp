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
// orientation. A closed fan repeats r0 at its end. The next centre is, by
// default (TokenizerOptions::bpt_centre), the previous ring's vertex with
// the most faces not yet written, else the vertex with the most (ties: the
// lowest in sort order); a centre's faces that do not form
// one fan (a non-manifold or inconsistently oriented neighbourhood) are
// several patches with the same centre. bench/bpt_choices measures these
// choices against the others.
//
// References: a vertex outside the current block that is among the last R
// distinct vertices written (R = TokenizerOptions::bpt_refs) is one token,
// its place in that list (0 = the most recent), instead of a block and an
// offset; the current block becomes its block. Meshes revisit the vertices
// of the previous rings, and on the corpus the references take S_Ratio from
// 0.317 to below 0.30 (docs/tokenizers.md).
//
// Token values: ring offsets 0..S^3-1 (offset = (ox * S + oy) * S + oz),
// centre offsets S^3..2S^3-1, blocks 2S^3..2S^3+K^3-1, K = blocks per axis,
// a block index (bx * K + by) * K + bz, then R ring references and R centre
// references. Roles: 4 block, 5 centre, 6 ring vertex (a reference has its
// vertex's role).
//
// Grammar: a block first (and later only a block other than the current
// one, never two in a row, and always followed by an offset); a centre
// first; ring vertices unequal to their centre and to the ring vertex before
// them; a new centre, or the end, only after a ring of at least two
// vertices; a reference only to a vertex written and outside the current
// block. Coordinates stay below `bins` (the last block of an axis may be
// partial).
#pragma once

#include <array>
#include <vector>

#include "data/tokenizers/tokenizer.hpp"

namespace meshlm {

// The token layout for a number of bins and a block size, shared by the
// encoder, the decoder and the grammar.
struct BptLayout {
  int bins, block, blocks;  // blocks per axis = ceil(bins / block)
  int refs;                 // reference tokens of each kind
  BptLayout(int bins, int block_size, int refs = 0);

  int offsets() const { return block * block * block; }
  int block_count() const { return blocks * blocks * blocks; }
  int first_centre_offset() const { return offsets(); }
  int first_block() const { return 2 * offsets(); }
  int first_ring_ref() const { return first_block() + block_count(); }
  int first_centre_ref() const { return first_ring_ref() + refs; }
  int alphabet_size() const { return first_centre_ref() + refs; }
  // The place in the recent vertices that reference token t names.
  int ref_of(int t) const { return t - (t >= first_centre_ref() ? first_centre_ref() : first_ring_ref()); }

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

// The last `size` distinct vertices written, most recent last: what bpt's
// reference tokens index, kept alike by the encoder, decoder and grammar.
template <typename Vertex>
class RecentVertices {
 public:
  explicit RecentVertices(int size) : size_(static_cast<std::size_t>(size)) {}
  // The reference to v (0 = most recent), or -1 when v is not among them.
  int find(const Vertex& v) const {
    for (std::size_t k = 0; k < list_.size(); ++k)
      if (list_[list_.size() - 1 - k] == v) return static_cast<int>(k);
    return -1;
  }
  int count() const { return static_cast<int>(list_.size()); }
  const Vertex& at(int ref) const { return list_[list_.size() - 1 - static_cast<std::size_t>(ref)]; }
  void written(const Vertex& v) {
    if (size_ == 0) return;
    const int k = find(v);
    if (k >= 0) list_.erase(list_.end() - 1 - k);
    else if (list_.size() == size_) list_.erase(list_.begin());
    list_.push_back(v);
  }

 private:
  std::size_t size_;
  std::vector<Vertex> list_;
};

namespace bpt_role {
inline constexpr int kBlock = 4;
inline constexpr int kCentreOffset = 5;
inline constexpr int kOffset = 6;
}  // namespace bpt_role

}  // namespace meshlm
