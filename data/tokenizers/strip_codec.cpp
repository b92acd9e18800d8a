#include "data/tokenizers/strip_codec.hpp"

#include <string>

#include "data/error.hpp"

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

}  // namespace meshlm
