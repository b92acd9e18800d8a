#include "data/tokenizers/strip_codec.hpp"

#include <string>

#include "core/error.hpp"
#include "data/tokenizers/vertex_order.hpp"

namespace meshlm {

void StripFaces::add(int vertex, bool swap, MeshBuilder& builder) {
  if (count_ < 3) {
    (count_ == 0 ? a_ : count_ == 1 ? b_ : c_) = vertex;
    if (++count_ == 3) builder.add_face(a_, b_, c_);
    return;
  }
  if (swap) {
    builder.add_face(a_, c_, vertex);
    b_ = c_;
  } else {
    builder.add_face(b_, c_, vertex);
    a_ = b_;
    b_ = c_;
  }
  c_ = vertex;
  ++count_;
}

Encoded encode_coordinate_strips(const QuantizedMesh& sorted, const std::vector<Strip>& strips, int restart_token,
                                 int swap_token) {
  Encoded out;
  std::size_t size = strips.empty() ? 0 : strips.size() - 1;
  for (const Strip& strip : strips)
    for (const StripStep& step : strip) size += step.swap ? 4 : 3;
  out.tokens.reserve(size);
  out.roles.reserve(size);
  for (std::size_t s = 0; s < strips.size(); ++s) {
    if (s > 0) {
      out.tokens.push_back(restart_token);
      out.roles.push_back(role::kRestart);
    }
    for (std::size_t k = 0; k < strips[s].size(); ++k) {
      const StripStep& step = strips[s][k];
      if (step.swap) {
        out.tokens.push_back(swap_token);
        out.roles.push_back(role::kSwap);
      }
      const int base = k < 3 ? role::kStartX : role::kAddedX;
      for (int c = 0; c < 3; ++c) {
        out.tokens.push_back(sorted.vertices(step.vertex, c));
        out.roles.push_back(base + c);
      }
    }
  }
  return out;
}

QuantizedMesh decode_coordinate_strips(const std::vector<int>& tokens, int bins, int restart_token, int swap_token) {
  if (tokens.empty()) throw DecodeError(0, "empty sequence");
  const int alphabet = (swap_token >= 0 ? swap_token : restart_token) + 1;
  MeshBuilder builder(bins);
  StripFaces strip;
  bool pending_swap = false;
  std::size_t i = 0;
  while (i < tokens.size()) {
    const int t = tokens[i];
    if (t < 0 || t >= alphabet)
      throw DecodeError(i, "token " + std::to_string(t) + " is outside the alphabet [0, " + std::to_string(alphabet) + ")");
    if (t == restart_token) {
      if (pending_swap) throw DecodeError(i, "'&' right after a swap token; a vertex must follow it");
      if (strip.count() == 0) throw DecodeError(i, "'&' with no strip before it");
      if (strip.count() < 3) throw DecodeError(i, "'&' ends a strip of " + std::to_string(strip.count()) + " vertices (needs 3)");
      strip.restart();
      ++i;
      continue;
    }
    if (t == swap_token) {
      if (pending_swap) throw DecodeError(i, "two swap tokens in a row");
      if (strip.count() < 3) throw DecodeError(i, "swap token before the strip's first face is complete");
      pending_swap = true;
      ++i;
      continue;
    }
    int xyz[3];
    for (int c = 0; c < 3; ++c) {
      if (i + c >= tokens.size()) throw DecodeError(tokens.size(), "sequence ends inside a vertex");
      const int coord = tokens[i + c];
      if (coord < 0 || coord >= bins)
        throw DecodeError(i + c, "expected a coordinate in [0, " + std::to_string(bins) + "), got " + std::to_string(coord));
      xyz[c] = coord;
    }
    strip.add(builder.add_vertex(xyz[0], xyz[1], xyz[2]), pending_swap, builder);
    pending_swap = false;
    i += 3;
  }
  if (pending_swap) throw DecodeError(tokens.size(), "sequence ends after a swap token");
  if (strip.count() == 0) throw DecodeError(tokens.size(), "sequence ends with '&'");
  if (strip.count() < 3)
    throw DecodeError(tokens.size(), "sequence ends in a strip of " + std::to_string(strip.count()) + " vertices (needs 3)");
  return builder.finish();
}

namespace {

class CoordinateStripGrammar : public GrammarState {
 public:
  CoordinateStripGrammar(const TokenizerOptions& options, int restart_token, int swap_token)
      : bins_(options.bins), axes_(options.axes), restart_(restart_token), swap_(swap_token) {}

  void allowed(std::vector<char>* allowed) const override {
    allowed->assign(static_cast<std::size_t>((swap_ >= 0 ? swap_ : restart_) + 1), 0);
    for (int t = 0; t < bins_; ++t) (*allowed)[t] = coordinate_ok(t);
    if (vertex_.written == 0 && !pending_swap_ && strip_count_ >= 3) {
      (*allowed)[restart_] = 1;
      if (swap_ >= 0) (*allowed)[swap_] = 1;
    }
  }

  bool can_end() const override { return vertex_.written == 0 && !pending_swap_ && strip_count_ >= 3; }

  int role_of(int token) const override {
    if (token == restart_) return role::kRestart;
    if (token == swap_) return role::kSwap;
    return (strip_count_ < 3 ? role::kStartX : role::kAddedX) + vertex_.written;
  }

  void advance(int token) override {
    std::vector<char> ok;
    allowed(&ok);
    MESHLM_CHECK(token >= 0 && token < static_cast<int>(ok.size()) && ok[token],
                 "token " << token << " is not allowed here by the grammar");
    if (token == restart_) {
      prev_start_ = strip_first_;
      has_prev_start_ = true;
      strip_count_ = 0;
    } else if (token == swap_) {
      pending_swap_ = true;
    } else {
      vertex_.xyz[vertex_.written++] = token;
      if (vertex_.written == 3) {
        if (strip_count_ == 0) strip_first_ = vertex_.xyz;
        last_vertex_ = vertex_.xyz;
        ++strip_count_;
        pending_swap_ = false;
        vertex_ = PartialVertex{};
      }
    }
  }

  std::unique_ptr<GrammarState> clone() const override { return std::make_unique<CoordinateStripGrammar>(*this); }

 private:
  // A strip's first three vertices ascend, the first not before the previous
  // strip's first, and each leaves room for the ones still to come.
  bool coordinate_ok(int t) const {
    if (strip_count_ >= 3) return true;
    const std::int64_t hi = num_ranks(bins_) - 1 - (2 - strip_count_);
    std::int64_t lo = 0;
    if (strip_count_ == 0 && has_prev_start_) lo = sort_rank(prev_start_, axes_, bins_);
    if (strip_count_ > 0) lo = sort_rank(last_vertex_, axes_, bins_) + 1;
    return vertex_.can_complete_with(t, lo, hi, axes_, bins_);
  }

  int bins_;
  AxisOrder axes_;
  int restart_, swap_;
  PartialVertex vertex_;
  int strip_count_ = 0;
  bool pending_swap_ = false;
  bool has_prev_start_ = false;
  std::array<int, 3> strip_first_{}, prev_start_{}, last_vertex_{};
};

}  // namespace

std::unique_ptr<GrammarState> coordinate_strip_grammar(const TokenizerOptions& options, int restart_token, int swap_token) {
  return std::make_unique<CoordinateStripGrammar>(options, restart_token, swap_token);
}

}  // namespace meshlm
