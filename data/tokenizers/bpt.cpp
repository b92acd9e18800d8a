#include "data/tokenizers/bpt.hpp"

#include <algorithm>
#include <climits>
#include <cstdint>
#include <functional>
#include <numeric>
#include <tuple>

#include "core/error.hpp"
#include "data/tokenizers/factories.hpp"
#include "data/tokenizers/mesh_builder.hpp"
#include "data/tokenizers/vertex_order.hpp"

namespace meshlm {

BptLayout::BptLayout(int bins_, int block_size, int refs_) : bins(bins_), block(std::min(block_size, bins_)), refs(refs_) {
  MESHLM_CHECK(bins >= 1, "bins must be positive, got " << bins);
  MESHLM_CHECK(block_size >= 1, "bpt block size must be positive, got " << block_size);
  MESHLM_CHECK(refs >= 0, "bpt reference count must not be negative, got " << refs);
  blocks = (bins + block - 1) / block;
  // The alphabet grows with the cube of both the block and the block count,
  // so the int arithmetic below would wrap for sizes the CLI accepts: check
  // it in 64 bits first.
  const std::int64_t cube_block = std::int64_t{block} * block * block,
                     cube_blocks = std::int64_t{blocks} * blocks * blocks,
                     alphabet = 2 * cube_block + cube_blocks + 2 * std::int64_t{refs};
  MESHLM_CHECK(alphabet <= kMaxAlphabetSize,
               "bins " << bins << " with bpt block " << block_size << " and " << refs << " references make an alphabet of "
                       << alphabet << " tokens (2*" << block << "^3 offsets + " << blocks << "^3 blocks + 2*" << refs
                       << " references), more than the " << kMaxAlphabetSize
                       << " an embedding may hold; choose a block nearer the cube root of bins");
}

std::array<int, 3> BptLayout::vertex(int b, int offset) const {
  const int bx = b / (blocks * blocks), by = (b / blocks) % blocks, bz = b % blocks;
  const int ox = offset / (block * block), oy = (offset / block) % block, oz = offset % block;
  return {bx * block + ox, by * block + oy, bz * block + oz};
}

namespace {

// Faces around one centre as ring edges a -> b (face (c, a, b)); `slot`
// numbers the centre's faces.
struct RingEdge {
  int from, to, slot;
  bool operator<(const RingEdge& o) const { return std::tie(from, to, slot) < std::tie(o.from, o.to, o.slot); }
};

// Splits a centre's faces into trails of the ring graph, each a fan of
// consecutive faces. Oriented, a fan follows a -> b and starts where a ring
// vertex has more edges out than in; otherwise the edges go both ways and a
// fan starts at a vertex of odd degree. The lowest such vertex first, else
// the lowest vertex left (a closed fan); a walk takes the lowest edge left.
// Manifold fans come out whole (consistently oriented ones, when oriented);
// anything else comes out in pieces, still every face once.
std::vector<std::vector<RingEdge>> fans_of(std::vector<RingEdge> edges, bool oriented) {
  const std::size_t faces = edges.size();
  // Per ring vertex: oriented, out - in; otherwise the degree's parity.
  std::vector<std::pair<int, int>> balance;
  for (const RingEdge& e : edges) {
    balance.push_back({e.from, 0});
    balance.push_back({e.to, 0});
  }
  std::sort(balance.begin(), balance.end());
  balance.erase(std::unique(balance.begin(), balance.end()), balance.end());
  auto balance_of = [&](int v) -> int& { return std::lower_bound(balance.begin(), balance.end(), std::pair<int, int>{v, INT_MIN})->second; };
  auto take = [&](const RingEdge& e, int sign) {
    if (oriented) {
      balance_of(e.from) += sign;
      balance_of(e.to) -= sign;
    } else {
      balance_of(e.from) ^= 1;
      balance_of(e.to) ^= 1;
    }
  };
  for (const RingEdge& e : edges) take(e, 1);
  if (!oriented)
    for (std::size_t k = 0; k < faces; ++k) edges.push_back({edges[k].to, edges[k].from, edges[k].slot});
  std::sort(edges.begin(), edges.end());
  std::vector<char> taken(faces, 0);
  std::size_t left = faces;
  auto next_from = [&](int x) -> const RingEdge* {
    for (auto it = std::lower_bound(edges.begin(), edges.end(), RingEdge{x, -1, -1}); it != edges.end() && it->from == x; ++it)
      if (!taken[static_cast<std::size_t>(it->slot)]) return &*it;
    return nullptr;
  };
  std::vector<std::vector<RingEdge>> fans;
  while (left > 0) {
    int start = -1, any = -1;
    for (const auto& [v, b] : balance) {
      if (!next_from(v)) continue;
      if (any < 0) any = v;
      if (b > 0) {
        start = v;
        break;
      }
    }
    if (start < 0) start = any;
    std::vector<RingEdge> fan;
    for (const RingEdge* e = next_from(start); e; e = next_from(e->to)) {
      taken[static_cast<std::size_t>(e->slot)] = 1;
      --left;
      take(*e, -1);
      fan.push_back(*e);
    }
    fans.push_back(std::move(fan));
  }
  return fans;
}

// The next patch centre, by TokenizerOptions::bpt_centre. Faces left only
// decrease, so a bucket per count (a min-heap of vertices, stale entries
// dropped when they surface) finds the most in amortized constant time.
class CentreChooser {
 public:
  CentreChooser(TokenizerOptions::BptCentre rule, const std::vector<int>& remaining) : rule_(rule), remaining_(remaining) {
    for (std::size_t v = 0; v < remaining.size(); ++v) face_used(static_cast<int>(v));
  }
  // Call after remaining[v] changed.
  void face_used(int v) {
    const int d = remaining_[v];
    if (d <= 0) return;
    if (static_cast<std::size_t>(d) >= buckets_.size()) buckets_.resize(static_cast<std::size_t>(d) + 1);
    auto& b = buckets_[static_cast<std::size_t>(d)];
    b.push_back(v);
    std::push_heap(b.begin(), b.end(), std::greater<int>());
    top_ = std::max(top_, d);
  }
  int next(const std::vector<int>& last_ring) {
    using Rule = TokenizerOptions::BptCentre;
    if (rule_ == Rule::kLowest) {
      while (remaining_[lowest_] == 0) ++lowest_;
      return lowest_;
    }
    if (rule_ == Rule::kRingMostFaces) {
      int c = -1;
      for (int v : last_ring)
        if (remaining_[v] > 0 && (c < 0 || remaining_[v] > remaining_[c])) c = v;
      if (c >= 0) return c;
    }
    for (;; --top_) {
      auto& b = buckets_[static_cast<std::size_t>(top_)];
      while (!b.empty() && remaining_[b.front()] != top_) {
        std::pop_heap(b.begin(), b.end(), std::greater<int>());
        b.pop_back();
      }
      if (!b.empty()) break;
    }
    for (int v : last_ring)
      if (remaining_[v] == top_) return v;
    return buckets_[static_cast<std::size_t>(top_)].front();
  }

 private:
  TokenizerOptions::BptCentre rule_;
  const std::vector<int>& remaining_;
  std::vector<std::vector<int>> buckets_;
  int top_ = 0, lowest_ = 0;
};

std::unique_ptr<GrammarState> bpt_grammar(const TokenizerOptions& options);

class BptTokenizer : public Tokenizer {
 public:
  explicit BptTokenizer(const TokenizerOptions& o) : Tokenizer(o), layout_(o.bins, o.bpt_block, o.bpt_refs) {}
  std::string name() const override { return "bpt"; }
  int alphabet_size() const override { return layout_.alphabet_size(); }
  int num_roles() const override { return 7; }
  std::unique_ptr<GrammarState> grammar() const override { return bpt_grammar(options()); }

  Encoded encode(const QuantizedMesh& mesh) const override {
    const Eigen::Index nv = mesh.vertices.rows(), nf = mesh.faces.rows();
    // Vertices in sort order, so that ties go the same way for every
    // numbering of one mesh; faces keep their orientation.
    const SortedVertices sorted = sort_vertices(mesh, options().axes, bins());
    const auto& xyz = sorted.xyz;
    const auto& order = sorted.order;
    const auto& rank = sorted.rank;
    std::vector<std::array<int, 3>> faces(static_cast<std::size_t>(nf));
    std::vector<std::vector<int>> incident(static_cast<std::size_t>(nv));
    for (Eigen::Index f = 0; f < nf; ++f) {
      for (int k = 0; k < 3; ++k) {
        faces[f][k] = rank[mesh.faces(f, k)];
        incident[faces[f][k]].push_back(static_cast<int>(f));
      }
    }
    std::vector<int> remaining(static_cast<std::size_t>(nv));
    for (Eigen::Index v = 0; v < nv; ++v) remaining[v] = static_cast<int>(incident[v].size());
    std::vector<char> used(static_cast<std::size_t>(nf), 0);

    Encoded out;
    int current = -1;  // the block of the vertex written last
    RecentVertices<std::array<int, 3>> recent(layout_.refs);
    auto put_vertex = [&](int v, bool centre) {
      const std::array<int, 3>& p = xyz[order[v]];
      const int role = centre ? bpt_role::kCentreOffset : bpt_role::kOffset;
      const int block = layout_.block_of(p);
      const int ref = block != current ? recent.find(p) : -1;
      if (ref >= 0) {
        out.tokens.push_back((centre ? layout_.first_centre_ref() : layout_.first_ring_ref()) + ref);
        out.roles.push_back(role);
      } else {
        if (block != current) {
          out.tokens.push_back(layout_.first_block() + block);
          out.roles.push_back(bpt_role::kBlock);
        }
        out.tokens.push_back((centre ? layout_.first_centre_offset() : 0) + layout_.offset_of(p));
        out.roles.push_back(role);
      }
      current = block;
      recent.written(p);
    };
    Eigen::Index left = nf;
    CentreChooser chooser(options().bpt_centre, remaining);
    std::vector<int> last_ring;
    while (left > 0) {
      const int c = chooser.next(last_ring);
      std::vector<RingEdge> edges;
      std::vector<int> slot_face;
      for (int f : incident[c]) {
        if (used[f]) continue;
        const auto& t = faces[f];
        const int at = t[0] == c ? 0 : t[1] == c ? 1 : 2;
        edges.push_back({t[(at + 1) % 3], t[(at + 2) % 3], static_cast<int>(slot_face.size())});
        slot_face.push_back(f);
      }
      last_ring.clear();
      for (const auto& fan : fans_of(std::move(edges), options().bpt_oriented)) {
        put_vertex(c, true);
        put_vertex(fan.front().from, false);
        last_ring.push_back(fan.front().from);
        for (const RingEdge& e : fan) {
          put_vertex(e.to, false);
          last_ring.push_back(e.to);
          const int f = slot_face[static_cast<std::size_t>(e.slot)];
          used[f] = 1;
          for (int v : faces[f]) {
            --remaining[v];
            chooser.face_used(v);
          }
          --left;
        }
      }
    }
    return out;
  }

  QuantizedMesh decode(const std::vector<int>& tokens) const override {
    if (tokens.empty()) throw DecodeError(0, "empty sequence");
    const BptLayout& L = layout_;
    MeshBuilder builder(bins());
    int current = -1, ring = -1, centre_id = -1, prev_id = -1;  // ring: -1 before the first centre
    bool pending = false;  // a block token waits for its vertex
    std::array<int, 3> centre{}, prev{};
    RecentVertices<std::array<int, 3>> recent(L.refs);
    for (std::size_t i = 0; i < tokens.size(); ++i) {
      const int t = tokens[i];
      if (t < 0 || t >= L.alphabet_size())
        throw DecodeError(i, "token " + std::to_string(t) + " is outside bpt's alphabet [0, " +
                                 std::to_string(L.alphabet_size()) + ")");
      bool is_centre;
      std::array<int, 3> p;
      if (t >= L.first_ring_ref()) {
        if (pending) throw DecodeError(i, "a reference follows a block token (a block is followed by an offset)");
        is_centre = t >= L.first_centre_ref();
        const int ref = L.ref_of(t);
        if (ref >= recent.count())
          throw DecodeError(i, "reference " + std::to_string(ref) + " names a vertex not written (" +
                                   std::to_string(recent.count()) + " distinct vertices so far)");
        p = recent.at(ref);
        if (L.block_of(p) == current)
          throw DecodeError(i, "reference " + std::to_string(ref) + " names a vertex of the current block (written as its offset)");
        current = L.block_of(p);
      } else if (t >= L.first_block()) {
        if (pending) throw DecodeError(i, "a block token follows a block token");
        if (t - L.first_block() == current) throw DecodeError(i, "block token " + std::to_string(t) + " repeats the current block");
        current = t - L.first_block();
        pending = true;
        continue;
      } else {
        if (current < 0)
          throw DecodeError(i, "a vertex before any block token (the sequence starts with a block, " +
                                   std::to_string(L.first_block()) + ".." + std::to_string(L.first_ring_ref() - 1) + ")");
        is_centre = t >= L.first_centre_offset();
        p = L.vertex(current, t % L.offsets());
        if (!L.valid(p))
          throw DecodeError(i, "offset " + std::to_string(t % L.offsets()) + " in block " + std::to_string(current) +
                                   " lies outside the grid of " + std::to_string(bins()) + " bins");
        pending = false;
      }
      recent.written(p);
      if (is_centre) {
        if (ring >= 0 && ring < 2)
          throw DecodeError(i, "a new patch starts after a ring of " + std::to_string(ring) + " vertex (needs 2 for a face)");
        centre = prev = p;
        centre_id = prev_id = builder.add_vertex(p[0], p[1], p[2]);
        ring = 0;
        continue;
      }
      if (ring < 0) throw DecodeError(i, "a ring vertex before the first patch centre");
      if (p == centre) throw DecodeError(i, "ring vertex equals its patch's centre");
      if (ring > 0 && p == prev) throw DecodeError(i, "ring vertex repeats the one before it");
      const int id = builder.add_vertex(p[0], p[1], p[2]);
      if (ring > 0) builder.add_face(centre_id, prev_id, id);
      prev = p;
      prev_id = id;
      ++ring;
    }
    if (pending) throw DecodeError(tokens.size(), "sequence ends after a block token");
    if (ring < 2) throw DecodeError(tokens.size(), "sequence ends inside a patch (needs a centre and two ring vertices)");
    return builder.finish();
  }

 private:
  BptLayout layout_;
};

// The decoder's checks as masks: see bpt.hpp's grammar.
class BptGrammar : public GrammarState {
 public:
  explicit BptGrammar(const TokenizerOptions& o) : L_(o.bins, o.bpt_block, o.bpt_refs), recent_(o.bpt_refs) {}

  void allowed(std::vector<char>* allowed) const override {
    allowed->resize(static_cast<std::size_t>(L_.alphabet_size()));
    for (int t = 0; t < L_.alphabet_size(); ++t) (*allowed)[t] = ok(t);
  }
  bool can_end() const override { return ring_ >= 2 && !pending_; }
  int role_of(int token) const override {
    if (token >= L_.first_centre_ref()) return bpt_role::kCentreOffset;
    if (token >= L_.first_ring_ref()) return bpt_role::kOffset;
    if (token >= L_.first_block()) return bpt_role::kBlock;
    return token >= L_.first_centre_offset() ? bpt_role::kCentreOffset : bpt_role::kOffset;
  }
  void advance(int token) override {
    MESHLM_CHECK(ok(token), "token " << token << " is not allowed here by the grammar");
    if (token >= L_.first_ring_ref()) {
      prev_ = recent_.at(L_.ref_of(token));
      current_ = L_.block_of(prev_);
    } else if (token >= L_.first_block()) {
      current_ = token - L_.first_block();
      pending_ = true;
      return;
    } else {
      prev_ = L_.vertex(current_, token % L_.offsets());
    }
    pending_ = false;
    recent_.written(prev_);
    if (token >= L_.first_centre_ref() || (token >= L_.first_centre_offset() && token < L_.first_block())) {
      centre_ = prev_;
      ring_ = 0;
    } else {
      ++ring_;
    }
  }
  std::unique_ptr<GrammarState> clone() const override { return std::make_unique<BptGrammar>(*this); }

 private:
  bool ok(int t) const {
    if (t < 0 || t >= L_.alphabet_size()) return false;
    const bool centre_ok = ring_ < 0 || ring_ >= 2;
    if (t >= L_.first_ring_ref()) {
      const int ref = L_.ref_of(t);
      if (pending_ || ref >= recent_.count()) return false;
      const std::array<int, 3>& p = recent_.at(ref);
      if (L_.block_of(p) == current_) return false;
      if (t >= L_.first_centre_ref()) return centre_ok;
      return ring_ >= 0 && p != centre_ && p != prev_;
    }
    if (t >= L_.first_block()) {
      const int b = t - L_.first_block();
      return !pending_ && b != current_ && (centre_ok || has_ring_cell(b));
    }
    if (current_ < 0) return false;
    const std::array<int, 3> p = L_.vertex(current_, t % L_.offsets());
    if (!L_.valid(p)) return false;
    if (t >= L_.first_centre_offset()) return centre_ok;
    return ring_ >= 0 && p != centre_ && p != prev_;
  }
  // Whether block b has a cell inside the grid other than the centre, so that
  // a block token inside a ring never leaves nothing to write.
  bool has_ring_cell(int b) const {
    const std::array<int, 3> first = L_.vertex(b, 0);
    int cells = 1;
    for (int k = 0; k < 3; ++k) cells *= std::min(L_.block, L_.bins - first[k]);
    return cells > 1 || first != centre_;
  }

  BptLayout L_;
  RecentVertices<std::array<int, 3>> recent_;
  int current_ = -1, ring_ = -1;
  bool pending_ = false;
  std::array<int, 3> centre_{}, prev_{};
};

std::unique_ptr<GrammarState> bpt_grammar(const TokenizerOptions& options) { return std::make_unique<BptGrammar>(options); }

}  // namespace

std::unique_ptr<Tokenizer> make_bpt_tokenizer(const TokenizerOptions& options) {
  return std::make_unique<BptTokenizer>(options);
}

}  // namespace meshlm
