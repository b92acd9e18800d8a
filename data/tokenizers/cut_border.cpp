#include "data/tokenizers/cut_border.hpp"

#include <algorithm>

namespace meshlm {

int CutBorder::new_edge(int from, int to) {
  const int id = static_cast<int>(open_.size());
  keys_.push_back(key(from, to));
  next_same_.push_back(-1);
  auto twin = open_by_key_.find(key(to, from));
  if (twin != open_by_key_.end()) {
    // The most recent twin: a fixed choice, so that the encoder and the
    // decoder glue the same pair where an edge has several (non-manifold).
    const int glued = twin->second;
    open_[static_cast<std::size_t>(glued)] = 0;
    if (next_same_[static_cast<std::size_t>(glued)] < 0)
      open_by_key_.erase(twin);
    else
      twin->second = next_same_[static_cast<std::size_t>(glued)];
    open_.push_back(0);
    return id;
  }
  open_.push_back(1);
  auto [head, inserted] = open_by_key_.emplace(keys_.back(), id);
  if (!inserted) {
    next_same_.back() = head->second;
    head->second = id;
  }
  return id;
}

void CutBorder::close(int edge) {
  const auto e = static_cast<std::size_t>(edge);
  if (!open_[e]) return;
  open_[e] = 0;
  auto head = open_by_key_.find(keys_[e]);
  if (head->second == edge) {
    if (next_same_[e] < 0)
      open_by_key_.erase(head);
    else
      head->second = next_same_[e];
    return;
  }
  int at = head->second;
  while (next_same_[static_cast<std::size_t>(at)] != edge) at = next_same_[static_cast<std::size_t>(at)];
  next_same_[static_cast<std::size_t>(at)] = next_same_[e];
}

bool CutBorder::any_open(const Loop& loop) const {
  return std::any_of(loop.begin(), loop.end(), [&](const Element& e) { return open_[static_cast<std::size_t>(e.edge)] != 0; });
}

void CutBorder::settle() {
  while (!loops_.empty()) {
    Loop& loop = loops_.back();
    for (std::size_t turns = 0; turns < loop.size(); ++turns) {
      if (open_[static_cast<std::size_t>(loop.front().edge)]) return;
      loop.push_back(loop.front());
      loop.pop_front();
    }
    loops_.pop_back();
  }
}

void CutBorder::start(int v0, int v1, int v2) {
  Loop loop;
  loop.push_back({v0, new_edge(v0, v1)});
  loop.push_back({v1, new_edge(v1, v2)});
  loop.push_back({v2, new_edge(v2, v0)});
  loops_.push_back(std::move(loop));
  settle();
}

void CutBorder::attach(int j) {
  Loop& loop = loops_.back();
  const std::size_t n = loop.size(), at_j = static_cast<std::size_t>(j);
  const int a = loop[0].vertex, b = loop[1].vertex, t = loop[at_j].vertex;
  close(loop[0].edge);
  // The loop a b e2 .. e(j-1) t .. e(n-1) becomes two: A = t b .. e(j-1)
  // (closed by the new edge t -> b) and B = a t .. e(n-1) (closed by a -> t).
  // The shorter side moves, so a step costs the distance to its tip.
  Loop side;
  if (at_j - 1 <= n - at_j) {
    loop.pop_front();
    for (std::size_t i = 1; i < at_j; ++i) {
      side.push_back(loop.front());
      loop.pop_front();
    }
    const int at = new_edge(a, t);
    side.push_front({t, new_edge(t, b)});
    loop.push_front({a, at});
  } else {
    for (std::size_t i = at_j; i < n; ++i) {
      side.push_front(loop.back());
      loop.pop_back();
    }
    loop.pop_front();
    side.push_front({a, new_edge(a, t)});
    loop.push_front({t, new_edge(t, b)});
    std::swap(loop, side);
  }
  // `loop` is B, `side` is A: B goes on with the gate a -> t (the traversal
  // keeps turning around a), A waits below it.
  Loop b_loop = std::move(loop);
  loops_.pop_back();
  if (side.size() > 3 || any_open(side)) loops_.push_back(std::move(side));
  loops_.push_back(std::move(b_loop));
  settle();
}

void CutBorder::add_vertex(int t) {
  Loop& loop = loops_.back();
  const int a = loop[0].vertex, b = loop[1].vertex;
  close(loop[0].edge);
  loop.pop_front();
  const int at = new_edge(a, t);
  loop.push_front({t, new_edge(t, b)});
  loop.push_front({a, at});
  settle();
}

void CutBorder::close_gate() {
  close(loops_.back()[0].edge);
  settle();
}

void CutBorder::clear() {
  // Edge by edge rather than clearing the map, whose buckets would cost a
  // component each (a game asset has hundreds of small components).
  for (const Loop& loop : loops_)
    for (const Element& e : loop) close(e.edge);
  loops_.clear();
}

}  // namespace meshlm
