// EdgeBreaker (Rossignac 1999; Rossignac, Safonova and Szymczak, "Edgebreaker
// on a Corner Table", 2001) as a token sequence, written from the papers.
//
// The traversal grows a region of written faces from a first face and walks
// its border (cut_border.hpp). Each further face is the one across the gate
// edge a -> b, written as its CLERS label: C is a vertex token (the tip is
// new, its coordinates follow), R, L and E attach the tip to the border
// vertex after b, before a, or both (a loop of three), S attaches it to a
// border vertex further away and splits the loop, written as its distance:
// S+k is the vertex k places after b, S-k the one k places before a (R is
// S+1 and L is S-1, one token each). A tip beyond `reach` places in either
// direction, or on another loop (a handle), is written as a C on the vertex
// seen before: one vertex, written twice, decoded as one by its
// coordinates.
//
// Beyond the papers, for meshes that are not closed oriented manifolds:
// B says the gate has no face across it (a hole's edge, or a face of the
// other orientation, which comes later); `&` ends a component and starts the
// next, so the B's a component still owes at its end are never written (nor
// at the end of the sequence); faces an orientation-following walk cannot
// reach start components of their own. Nothing is refused.
//
// Vertices use bpt's block-wise indexing (bpt.hpp: a block token where the
// block changes, then an offset). Token values: offsets 0..S^3-1, blocks
// S^3..S^3+K^3-1, then '&', B, E, S+1..S+reach, S-1..S-reach. Roles: 3 '&',
// 4 block, 5 a component's first-face vertex, 6 a C vertex, 7 a label.
//
// Grammar: a component starts with three different vertices; at a gate,
// any label whose tip exists and differs from a and b, or a C vertex other
// than a and b; '&' and the end once a face is written; after a component's
// last loop closes, only '&' or the end.
#pragma once

#include "data/tokenizers/bpt.hpp"

namespace meshlm {

struct EdgebreakerLayout {
  BptLayout vertices;
  int reach;
  EdgebreakerLayout(int bins, int block, int reach);

  int offsets() const { return vertices.offsets(); }
  int first_block() const { return offsets(); }
  int restart() const { return offsets() + vertices.block_count(); }
  int boundary() const { return restart() + 1; }
  int end_label() const { return restart() + 2; }
  int forward(int k) const { return restart() + 2 + k; }           // S+k, 1 <= k <= reach
  int backward(int k) const { return restart() + 2 + reach + k; }  // S-k
  int alphabet_size() const { return restart() + 3 + 2 * reach; }
};

namespace edgebreaker_role {
inline constexpr int kRestart = 3;
inline constexpr int kBlock = 4;
inline constexpr int kFirstFaceVertex = 5;
inline constexpr int kNewVertex = 6;
inline constexpr int kLabel = 7;
}  // namespace edgebreaker_role

}  // namespace meshlm
