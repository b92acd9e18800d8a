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

std::unique_ptr<Tokenizer> make_tokenizer(const std::string& name, const TokenizerOptions& options) {
  auto it = registry().find(name);
  if (it == registry().end()) MESHLM_FAIL("unknown tokenizer '" << name << "' (valid: " << joined_tokenizer_names(", ") << ")");
  MESHLM_CHECK(options.bins >= 2, "tokenizer bins must be at least 2, got " << options.bins);
  return it->second(options);
}

}  // namespace meshlm
