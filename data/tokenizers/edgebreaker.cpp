#include "data/tokenizers/edgebreaker.hpp"

#include <algorithm>
#include <numeric>
#include <unordered_map>

#include "core/error.hpp"
#include "data/mesh/clean.hpp"
#include "data/mesh/pack.hpp"
#include "data/tokenizers/cut_border.hpp"
#include "data/tokenizers/factories.hpp"
#include "data/tokenizers/vertex_order.hpp"

namespace meshlm {

EdgebreakerLayout::EdgebreakerLayout(int bins, int block, int reach_) : vertices(bins, block), reach(reach_) {
  MESHLM_CHECK(reach >= 1 && reach <= kMaxAlphabetSize,
               "edgebreaker reach must be in [1, " << kMaxAlphabetSize << "], got " << reach);
}

namespace {

std::uint64_t edge_key(int from, int to) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(from)) << 32) | static_cast<std::uint32_t>(to);
}

// What the decoder knows after each token, and so what may come next: the
// one state machine behind decode() and the grammar.
class EdgebreakerMachine {
 public:
  explicit EdgebreakerMachine(const EdgebreakerLayout& layout) : L_(layout) {}

  // nullptr when `t` may come next, else the reason it may not.
  const char* reject(int t) const {
    if (t < 0 || t >= L_.alphabet_size()) return "is outside edgebreaker's alphabet";
    if (t < L_.offsets()) {
      if (current_block_ < 0) return "is a vertex offset before any block token (a sequence starts with a block)";
      const std::array<int, 3> p = L_.vertices.vertex(current_block_, t);
      if (!L_.vertices.valid(p)) return "lies outside the grid (a partial last block)";
      if (phase_ == Phase::kDone) return "is a vertex after the component's border has closed (the next component needs '&')";
      if (is_excluded(p))
        return phase_ == Phase::kFirstFace ? "repeats a vertex of the component's first face" : "equals an end of the gate edge";
      return nullptr;
    }
    if (pending_) return "follows a block token (a vertex offset must)";
    if (t < L_.restart()) {
      const int b = t - L_.first_block();
      if (b == current_block_) return "repeats the current block";
      if (phase_ == Phase::kDone) return "is a block after the component's border has closed (the next component needs '&')";
      if (!has_free_cell(b)) return "names a block with no cell left for this vertex";
      return nullptr;
    }
    if (phase_ == Phase::kFirstFace) return "comes before the component's first face is complete";
    if (t == L_.restart()) return nullptr;
    if (phase_ == Phase::kDone) return "is a label after the component's border has closed (only '&' or the end may follow)";
    if (t == L_.boundary()) return nullptr;
    const int n = border_.size(), j = tip_index(t);
    if (t == L_.end_label()) {
      if (n != 3) return "is E, which needs a gate loop of 3 vertices";
    } else if (n <= 3) {
      return "is an R/L/S label on a loop of 3 or fewer vertices (a loop of 3 is closed with E)";
    } else if (j < 2 || j >= n) {
      return "reaches past the gate's loop";
    }
    const int tip = border_.at(j);
    if (tip == border_.gate_from() || tip == border_.gate_to()) return "attaches a tip that equals an end of the gate edge";
    return nullptr;
  }

  int role_of(int t) const {
    if (t < L_.offsets()) return phase_ == Phase::kFirstFace ? edgebreaker_role::kFirstFaceVertex : edgebreaker_role::kNewVertex;
    if (t < L_.restart()) return edgebreaker_role::kBlock;
    return t == L_.restart() ? edgebreaker_role::kRestart : edgebreaker_role::kLabel;
  }

  // `t` must have passed reject().
  void advance(int t) {
    if (t < L_.offsets()) {
      pending_ = false;
      const int v = vertex_id(L_.vertices.vertex(current_block_, t));
      if (phase_ == Phase::kFirstFace) {
        first_[first_count_++] = v;
        if (first_count_ == 3) {
          faces_.push_back(first_);
          border_.start(first_[0], first_[1], first_[2]);
          first_count_ = 0;
        }
      } else {
        faces_.push_back({border_.gate_to(), border_.gate_from(), v});
        border_.add_vertex(v);
      }
    } else if (t < L_.restart()) {
      current_block_ = t - L_.first_block();
      pending_ = true;
      return;
    } else if (t == L_.restart()) {
      border_.clear();
      phase_ = Phase::kFirstFace;
      return;
    } else if (t == L_.boundary()) {
      border_.close_gate();
    } else {
      const int j = tip_index(t);
      faces_.push_back({border_.gate_to(), border_.gate_from(), border_.at(j)});
      border_.attach(j);
    }
    if (phase_ != Phase::kFirstFace || first_count_ == 0)
      phase_ = border_.has_gate() ? Phase::kGate : Phase::kDone;
  }

  bool can_end() const { return !pending_ && phase_ != Phase::kFirstFace; }
  bool pending() const { return pending_; }
  int loop_size() const { return phase_ == Phase::kGate ? border_.size() : 0; }
  const std::vector<std::array<int, 3>>& vertices() const { return xyz_; }
  const std::vector<std::array<int, 3>>& faces() const { return faces_; }

 private:
  enum class Phase { kFirstFace, kGate, kDone };

  // The loop index a label's tip sits at (E, S+k, S-k).
  int tip_index(int t) const {
    if (t == L_.end_label()) return 2;
    if (t < L_.backward(1)) return 1 + (t - L_.forward(0));
    return border_.size() - (t - L_.backward(0));
  }
  // Whether a vertex written now at `p` would repeat one of its face's.
  bool is_excluded(const std::array<int, 3>& p) const {
    auto at = [&](int v) { return xyz_[static_cast<std::size_t>(v)] == p; };
    if (phase_ == Phase::kFirstFace) return (first_count_ > 0 && at(first_[0])) || (first_count_ > 1 && at(first_[1]));
    return phase_ == Phase::kGate && (at(border_.gate_from()) || at(border_.gate_to()));
  }
  bool has_free_cell(int b) const {
    const std::array<int, 3> first = L_.vertices.vertex(b, 0);
    int cells = 1;
    for (int k = 0; k < 3; ++k) cells *= std::max(0, std::min(L_.vertices.block, L_.vertices.bins - first[k]));
    if (cells > 2) return true;  // at most two vertices are excluded
    for (int o = 0; o < L_.offsets(); ++o) {
      const std::array<int, 3> p = L_.vertices.vertex(b, o);
      if (L_.vertices.valid(p) && !is_excluded(p)) return true;
    }
    return false;
  }
  int vertex_id(const std::array<int, 3>& p) {
    auto [it, inserted] = id_of_.emplace(pack3(p[0], p[1], p[2]), static_cast<int>(xyz_.size()));
    if (inserted) xyz_.push_back(p);
    return it->second;
  }

  EdgebreakerLayout L_;
  Phase phase_ = Phase::kFirstFace;
  std::array<int, 3> first_{};
  int first_count_ = 0, current_block_ = -1;
  bool pending_ = false;
  CutBorder border_;
  std::vector<std::array<int, 3>> xyz_, faces_;
  std::unordered_map<std::uint64_t, int> id_of_;
};

std::string token_name(const EdgebreakerLayout& L, int t) {
  if (t < 0 || t >= L.alphabet_size()) return "token value " + std::to_string(t);
  if (t < L.offsets()) return "offset " + std::to_string(t);
  if (t < L.restart()) return "block " + std::to_string(t - L.first_block());
  if (t == L.restart()) return "'&'";
  if (t == L.boundary()) return "B";
  if (t == L.end_label()) return "E";
  if (t < L.backward(1)) return t == L.forward(1) ? "R" : "S+" + std::to_string(t - L.forward(0));
  return t == L.backward(1) ? "L" : "S-" + std::to_string(t - L.backward(0));
}

class EdgebreakerGrammar : public GrammarState {
 public:
  explicit EdgebreakerGrammar(const EdgebreakerLayout& L) : machine_(L), alphabet_(L.alphabet_size()) {}
  void allowed(std::vector<char>* allowed) const override {
    allowed->resize(static_cast<std::size_t>(alphabet_));
    for (int t = 0; t < alphabet_; ++t) (*allowed)[static_cast<std::size_t>(t)] = machine_.reject(t) == nullptr;
  }
  bool can_end() const override { return machine_.can_end(); }
  int role_of(int token) const override { return machine_.role_of(token); }
  void advance(int token) override {
    const char* why = machine_.reject(token);
    MESHLM_CHECK(why == nullptr, "token " << token << " is not allowed here by the grammar: it " << why);
    machine_.advance(token);
  }
  std::unique_ptr<GrammarState> clone() const override { return std::make_unique<EdgebreakerGrammar>(*this); }

 private:
  EdgebreakerMachine machine_;
  int alphabet_;
};

class EdgebreakerTokenizer : public Tokenizer {
 public:
  explicit EdgebreakerTokenizer(const TokenizerOptions& o) : Tokenizer(o), L_(o.bins, o.bpt_block, o.edgebreaker_reach) {}
  std::string name() const override { return "edgebreaker"; }
  int alphabet_size() const override { return L_.alphabet_size(); }
  int num_roles() const override { return 8; }
  std::unique_ptr<GrammarState> grammar() const override { return std::make_unique<EdgebreakerGrammar>(L_); }

  Encoded encode(const QuantizedMesh& mesh) const override {
    const Eigen::Index nf = mesh.faces.rows();
    // Vertices numbered in sort order, so that one mesh gives one sequence
    // however its file numbers it; faces keep their orientation.
    const SortedVertices sorted = sort_vertices(mesh, options().axes, bins());
    const auto& xyz = sorted.xyz;
    const auto& order = sorted.order;
    const auto& rank = sorted.rank;
    std::vector<std::array<int, 3>> faces(static_cast<std::size_t>(nf));
    // (directed edge, face holding it), sorted: the faces across a gate.
    std::vector<std::pair<std::uint64_t, int>> with_edge;
    with_edge.reserve(static_cast<std::size_t>(3 * nf));
    // Components start at the lowest face left (by its vertices in sort order).
    std::vector<std::pair<std::array<int, 3>, int>> starts;
    starts.reserve(static_cast<std::size_t>(nf));
    for (Eigen::Index f = 0; f < nf; ++f) {
      auto& t = faces[f];
      for (int k = 0; k < 3; ++k) t[k] = rank[mesh.faces(f, k)];
      std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
      for (int k = 0; k < 3; ++k) with_edge.push_back({edge_key(t[k], t[(k + 1) % 3]), static_cast<int>(f)});
      std::array<int, 3> sorted = t;
      std::sort(sorted.begin(), sorted.end());
      starts.push_back({sorted, static_cast<int>(f)});
    }
    std::sort(with_edge.begin(), with_edge.end());
    std::sort(starts.begin(), starts.end());

    Encoded out;
    int current = -1;
    auto put = [&](int token, int role) {
      out.tokens.push_back(token);
      out.roles.push_back(role);
    };
    auto put_vertex = [&](int v, int role) {
      const std::array<int, 3>& p = xyz[order[v]];
      if (L_.vertices.block_of(p) != current) {
        current = L_.vertices.block_of(p);
        put(L_.first_block() + current, edgebreaker_role::kBlock);
      }
      put(L_.vertices.offset_of(p), role);
    };
    std::vector<char> used(static_cast<std::size_t>(nf), 0);
    std::size_t needed = 0;  // tokens up to the last face: the B's after it are implied
    CutBorder border;
    for (const auto& [unused_key, f] : starts) {
      if (used[f]) continue;
      if (needed > 0) {
        out.tokens.resize(needed);
        out.roles.resize(needed);
        put(L_.restart(), edgebreaker_role::kRestart);
        border.clear();
      }
      used[f] = 1;
      for (int v : faces[f]) put_vertex(v, edgebreaker_role::kFirstFaceVertex);
      border.start(faces[f][0], faces[f][1], faces[f][2]);
      needed = out.tokens.size();
      while (border.has_gate()) {
        const int a = border.gate_from(), b = border.gate_to();
        int across = -1;
        const std::uint64_t wanted = edge_key(b, a);
        for (auto it = std::lower_bound(with_edge.begin(), with_edge.end(), std::pair<std::uint64_t, int>{wanted, -1});
             it != with_edge.end() && it->first == wanted; ++it)
          if (!used[it->second]) {
            across = it->second;
            break;
          }
        if (across < 0) {
          put(L_.boundary(), edgebreaker_role::kLabel);
          border.close_gate();
          continue;
        }
        used[across] = 1;
        const auto& g = faces[across];
        const int t = g[0] != a && g[0] != b ? g[0] : g[1] != a && g[1] != b ? g[1] : g[2];
        const int n = border.size();
        int label = -1, j = 0;
        if (n == 3 && border.at(2) == t) {
          label = L_.end_label();
          j = 2;
        }
        for (int k = 1; n > 3 && label < 0 && k <= std::min(L_.reach, n - 2); ++k) {
          if (border.at(1 + k) == t) {
            label = L_.forward(k);
            j = 1 + k;
          } else if (border.at(n - k) == t) {
            label = L_.backward(k);
            j = n - k;
          }
        }
        if (label >= 0) {
          put(label, edgebreaker_role::kLabel);
          border.attach(j);
        } else {
          put_vertex(t, edgebreaker_role::kNewVertex);
          border.add_vertex(t);
        }
        needed = out.tokens.size();
      }
    }
    out.tokens.resize(needed);
    out.roles.resize(needed);
    return out;
  }

  QuantizedMesh decode(const std::vector<int>& tokens) const override {
    if (tokens.empty()) throw DecodeError(0, "empty sequence");
    EdgebreakerMachine machine(L_);
    for (std::size_t i = 0; i < tokens.size(); ++i) {
      if (const char* why = machine.reject(tokens[i])) {
        std::string reason = token_name(L_, tokens[i]) + " " + why;
        if (machine.loop_size() > 0) reason += " (the gate's loop has " + std::to_string(machine.loop_size()) + " vertices)";
        throw DecodeError(i, reason);
      }
      machine.advance(tokens[i]);
    }
    if (!machine.can_end())
      throw DecodeError(tokens.size(), machine.pending() ? "sequence ends after a block token"
                                                         : "sequence ends inside a component's first face");
    return clean(quantized_mesh_from_lists(machine.vertices(), machine.faces(), bins()));
  }

 private:
  EdgebreakerLayout L_;
};

}  // namespace

std::unique_ptr<Tokenizer> make_edgebreaker_tokenizer(const TokenizerOptions& options) {
  return std::make_unique<EdgebreakerTokenizer>(options);
}

}  // namespace meshlm
