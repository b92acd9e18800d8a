#include "data/tokenizers/tokenizer.hpp"

#include <functional>
#include <map>

#include "core/error.hpp"
#include "data/tokenizers/factories.hpp"

namespace meshlm {
namespace {

using Factory = std::function<std::unique_ptr<Tokenizer>(const TokenizerOptions&)>;

const std::map<std::string, Factory>& registry() {
  static const std::map<std::string, Factory> r = {
      {"naive", make_naive_tokenizer},     {"unsort", make_unsort_tokenizer},
      {"polygen_amt", make_polygen_amt_tokenizer}, {"amt", make_amt_tokenizer},
      {"amt_swap", make_amt_swap_tokenizer},    {"bpt", make_bpt_tokenizer},
      {"edgebreaker", make_edgebreaker_tokenizer},
  };
  return r;
}

}  // namespace

const std::vector<std::string>& tokenizer_names() {
  static const std::vector<std::string> names = {"naive", "unsort", "polygen_amt", "amt", "amt_swap", "bpt", "edgebreaker"};
  return names;
}

std::string joined_tokenizer_names(const std::string& separator) {
  std::string out;
  for (const auto& n : tokenizer_names()) out += (out.empty() ? "" : separator) + n;
  return out;
}

namespace {
const std::vector<std::pair<TokenizerOptions::BptCentre, std::string>>& bpt_centre_names() {
  using Rule = TokenizerOptions::BptCentre;
  static const std::vector<std::pair<Rule, std::string>> names = {
      {Rule::kMostFaces, "most_faces"}, {Rule::kRingMostFaces, "ring_most_faces"}, {Rule::kLowest, "lowest"}};
  return names;
}
}  // namespace

TokenizerOptions::BptCentre parse_bpt_centre(const std::string& name) {
  for (const auto& [rule, n] : bpt_centre_names())
    if (n == name) return rule;
  MESHLM_FAIL("unknown bpt centre rule '" << name << "' (valid: most_faces, ring_most_faces, lowest)");
}

std::string bpt_centre_name(TokenizerOptions::BptCentre rule) {
  for (const auto& [r, n] : bpt_centre_names())
    if (r == rule) return n;
  MESHLM_FAIL("bpt centre rule " << static_cast<int>(rule) << " has no name");
}

std::unique_ptr<Tokenizer> make_tokenizer(const std::string& name, const TokenizerOptions& options) {
  auto it = registry().find(name);
  if (it == registry().end()) MESHLM_FAIL("unknown tokenizer '" << name << "' (valid: " << joined_tokenizer_names(", ") << ")");
  MESHLM_CHECK(options.bins >= 2 && options.bins <= kMaxAlphabetSize,
               "tokenizer bins must be in [2, " << kMaxAlphabetSize << "], got " << options.bins);
  MESHLM_CHECK(options.max_vertices >= 1 && options.max_vertices <= kMaxAlphabetSize,
               "tokenizer max_vertices must be in [1, " << kMaxAlphabetSize << "], got " << options.max_vertices);
  auto tokenizer = it->second(options);
  MESHLM_CHECK(tokenizer->alphabet_size() <= kMaxAlphabetSize,
               name << " with bins " << options.bins << " has " << tokenizer->alphabet_size() << " tokens, more than the "
                    << kMaxAlphabetSize << " an embedding may hold");
  return tokenizer;
}

}  // namespace meshlm
