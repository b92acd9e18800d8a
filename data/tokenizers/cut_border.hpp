// The border between the faces an EdgeBreaker traversal has written and the
// rest, as loops of vertices: the state that edgebreaker's encoder, decoder
// and grammar all step through the same way, so that a decoder reproduces
// every choice the encoder made without being told.
//
// A loop is a cycle of vertices v0 v1 ... v(n-1); its edge vi -> vi+1 is a
// directed edge of a written face (the face on its left). The gate is edge
// v0 -> v1 of the top loop, and the face across it, (v1, v0, t), is the next
// one written, with its tip t either a new vertex (C) or the loop's vertex
// at some index j (R is j = 2, L is j = n - 1, E is a loop of 3, S any other
// j, which splits the loop in two). Vertices are ids whose equality is
// equality of coordinates, so a vertex written twice (C on a vertex seen
// before) is still one vertex.
//
// One rule replaces EdgeBreaker's zipping and makes meshes with holes,
// handles, non-manifold edges or mixed orientation work unchanged: when a
// new border edge u -> v is made while v -> u is an open border edge
// anywhere, the two are glued and both close. A closed edge stays in its
// loop (it still counts for the indices j) but is never a gate; a loop with
// no open edge is dropped. After every step the top loop is turned until its
// gate is open.
#pragma once

#include <cstdint>
#include <deque>
#include <unordered_map>
#include <vector>

namespace meshlm {

class CutBorder {
 public:
  // A component's first face (v0, v1, v2); the gate becomes v0 -> v1.
  void start(int v0, int v1, int v2);
  // Whether an open border edge is left (the gate exists).
  bool has_gate() const { return !loops_.empty(); }
  int gate_from() const { return loops_.back()[0].vertex; }
  int gate_to() const { return loops_.back()[1].vertex; }
  // Vertices of the gate's loop, and its j-th (0 = gate_from, 1 = gate_to).
  int size() const { return static_cast<int>(loops_.back().size()); }
  int at(int j) const { return loops_.back()[static_cast<std::size_t>(j)].vertex; }

  // Face (gate_to, gate_from, at(j)), 2 <= j < size().
  void attach(int j);
  // Face (gate_to, gate_from, t), t written as a vertex (C).
  void add_vertex(int t);
  // The gate has no face across it.
  void close_gate();
  // Every open edge closes: the component ends.
  void clear();

 private:
  struct Element {
    int vertex, edge;  // edge: vertex -> the next element's vertex
  };
  using Loop = std::deque<Element>;

  static std::uint64_t key(int from, int to) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(from)) << 32) | static_cast<std::uint32_t>(to);
  }
  int new_edge(int from, int to);
  void close(int edge);
  bool any_open(const Loop& loop) const;
  void settle();

  std::vector<Loop> loops_;  // a stack: the top loop has the gate
  // Per edge id: open or not, its key, and the next open edge of the same
  // key (a list, most recent first, headed in open_by_key_).
  std::vector<char> open_;
  std::vector<std::uint64_t> keys_;
  std::vector<int> next_same_;
  std::unordered_map<std::uint64_t, int> open_by_key_;
};

}  // namespace meshlm
