#include "model/generator.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

#include <ATen/CPUGeneratorImpl.h>

#include "core/error.hpp"
#include "model/autocast.hpp"
#include "model/packed_linear.hpp"

namespace meshlm {

std::string to_string(GenerationStatus status) {
  switch (status) {
    case GenerationStatus::kEos: return "eos";
    case GenerationStatus::kLengthLimit: return "length_limit";
    case GenerationStatus::kInvalidToken: return "invalid_token";
  }
  return "unknown";
}

namespace {

// Logits of the last position of every row by running everything again (no
// cache): the baseline the cache is measured against. `tokens`, `roles`:
// (B, L) so far.
torch::Tensor recompute_last(MeshLM& model, const torch::Tensor& prefix, const torch::Tensor& tokens,
                             const torch::Tensor& roles) {
  OptDecoder& decoder = model->transformer->model->decoder;
  const int64_t b = prefix.size(0), p = prefix.size(1), l = tokens.size(1);
  const torch::Tensor x = torch::cat({prefix, decoder->embed(tokens, roles)}, 1);
  const torch::Tensor segment = torch::cat({torch::zeros({b, p}, torch::kLong), torch::ones({b, l}, torch::kLong)}, 1);
  const torch::Tensor positions =
      torch::cat({torch::arange(p, torch::kLong), model->config().target_start(p) + torch::arange(l, torch::kLong)})
          .unsqueeze(0)
          .expand({b, p + l});
  const torch::Tensor h = decoder->forward(x, segment, positions, {}, nullptr);
  return model->transformer->logits(h.index({torch::indexing::Slice(), -1}));
}

// The rows of `prefix` (B, P, H) that are the first of their values, and for
// each row the position among those of the one it equals. A shape's
// candidates (model/candidates.hpp) share one prefix.
std::pair<torch::Tensor, torch::Tensor> distinct_rows(const torch::Tensor& prefix) {
  const torch::Tensor flat = prefix.reshape({prefix.size(0), -1}).contiguous();
  const int64_t rows = flat.size(0);
  const std::size_t bytes = static_cast<std::size_t>(flat.size(1)) * flat.element_size();
  const auto* data = static_cast<const char*>(flat.data_ptr());
  std::vector<int64_t> firsts, copy_of(rows);
  for (int64_t b = 0; b < rows; ++b) {
    std::size_t k = 0;
    while (k < firsts.size() && std::memcmp(data + b * bytes, data + firsts[k] * bytes, bytes) != 0) ++k;
    if (k == firsts.size()) firsts.push_back(b);
    copy_of[b] = static_cast<int64_t>(k);
  }
  return {torch::tensor(firsts, torch::kLong), torch::tensor(copy_of, torch::kLong)};
}

// The decoder's state for the rows still generating: with the cache, its
// keys and values; without, the tokens so far. keep() drops finished rows,
// so that they cost nothing in later steps.
class DecoderState {
 public:
  DecoderState(MeshLM& model, const torch::Tensor& prefix, bool use_cache, bool bfloat16_cache)
      : model_(model), prefix_(prefix), use_cache_(use_cache) {
    cache_.bfloat16 = bfloat16_cache;
    if (!use_cache_) return;
    // The prefill once per distinct prefix (at batch 16 it is a quarter of
    // opt-125m's step, docs/evaluation.md), and its cache kept once for the
    // rows that share it, which the decode step then reads once. Its
    // logits would predict bos, which is forced.
    const auto [firsts, copy_of] = distinct_rows(prefix_);
    if (firsts.size(0) == prefix_.size(0)) {
      model_->prefill(prefix_, &cache_);
      return;
    }
    model_->prefill(prefix_.index_select(0, firsts), &cache_);
    cache_.share_rows(copy_of);
  }
  // Logits (A, vocab) after feeding one token per active row.
  torch::Tensor advance(const torch::Tensor& tokens, const torch::Tensor& roles) {
    if (use_cache_) return model_->step(tokens, roles, &cache_);
    tokens_ = tokens_.defined() ? torch::cat({tokens_, tokens.unsqueeze(1)}, 1) : tokens.unsqueeze(1);
    roles_ = roles_.defined() ? torch::cat({roles_, roles.unsqueeze(1)}, 1) : roles.unsqueeze(1);
    return recompute_last(model_, prefix_, tokens_, roles_);
  }
  void keep(const torch::Tensor& rows) {
    if (use_cache_) {
      cache_.keep_rows(rows);
      return;
    }
    prefix_ = prefix_.index_select(0, rows);
    tokens_ = tokens_.index_select(0, rows);
    roles_ = roles_.index_select(0, rows);
  }

 private:
  MeshLM& model_;
  torch::Tensor prefix_, tokens_, roles_;
  bool use_cache_;
  KVCache cache_;
};

// Fills row `a` of `m` (an accessor into the (A, vocab) mask) from a grammar:
// its tokens shifted by 3, eos where it may end.
void fill_mask(torch::TensorAccessor<bool, 1> m, GrammarState* grammar, bool use_grammar, int vocab,
               std::vector<char>* allowed) {
  if (!use_grammar) {
    for (int t = kTokenShift; t < vocab; ++t) m[t] = true;
    m[kEos] = true;
    return;
  }
  grammar->allowed(allowed);
  for (std::size_t t = 0; t < allowed->size(); ++t) m[static_cast<int64_t>(t) + kTokenShift] = (*allowed)[t] != 0;
  m[kEos] = grammar->can_end();
}

}  // namespace

torch::Tensor sampling_probabilities(const torch::Tensor& logits, double temperature, int top_k, double top_p) {
  MESHLM_CHECK(logits.dim() == 2 && temperature > 0, "sampling_probabilities: logits " << logits.sizes()
                                                                                      << ", temperature " << temperature);
  const torch::Tensor scores = logits.to(torch::kFloat32).contiguous();
  const int64_t rows = scores.size(0), vocab = scores.size(1);
  torch::Tensor probs = torch::zeros({rows, vocab});
  const float* in = scores.data_ptr<float>();
  float* out = probs.data_ptr<float>();
  const float inv_temperature = static_cast<float>(1.0 / temperature);
  std::vector<int64_t> order(vocab);
  std::vector<float> z(vocab);
  std::vector<double> e(vocab);
  for (int64_t a = 0; a < rows; ++a) {
    for (int64_t t = 0; t < vocab; ++t) z[t] = in[a * vocab + t] * inv_temperature;
    for (int64_t t = 0; t < vocab; ++t) order[t] = t;
    std::stable_sort(order.begin(), order.end(), [&](int64_t x, int64_t y) { return z[x] > z[y]; });
    // Top-k keeps every score at least the k-th largest (its ties too).
    int64_t kept = vocab;
    if (top_k > 0 && top_k < vocab)
      while (kept > top_k && z[order[kept - 1]] < z[order[top_k - 1]]) --kept;
    while (kept > 0 && z[order[kept - 1]] == -std::numeric_limits<float>::infinity()) --kept;
    if (kept == 0) continue;  // nothing allowed: a row of zeros draws token 0, which ends it as invalid
    // Softmax over the kept scores, in double, largest first.
    auto softmax = [&](int64_t n) {
      double sum = 0;
      for (int64_t i = 0; i < n; ++i) sum += e[i] = std::exp(static_cast<double>(z[order[i]]) - z[order[0]]);
      for (int64_t i = 0; i < n; ++i) e[i] /= sum;
    };
    softmax(kept);
    // Top-p drops a token once the ones before it reach p (the first stays).
    if (top_p < 1.0) {
      double before = 0;
      int64_t n = 0;
      while (n < kept && before < top_p) before += e[n++];
      if (n < kept) softmax(kept = n);
    }
    for (int64_t i = 0; i < kept; ++i) out[a * vocab + order[i]] = static_cast<float>(e[i]);
  }
  return probs;
}

torch::Tensor sample_rows(const torch::Tensor& probs, const std::vector<torch::Generator*>& generators) {
  MESHLM_CHECK(probs.dim() == 2 && probs.size(0) == static_cast<int64_t>(generators.size()),
               "sample_rows: " << generators.size() << " generators for probabilities of shape " << probs.sizes());
  torch::Tensor draws = torch::empty_like(probs, torch::MemoryFormat::Contiguous);
  for (int64_t a = 0; a < probs.size(0); ++a) draws.select(0, a).exponential_(1.0, *generators[static_cast<std::size_t>(a)]);
  return probs.div(draws).argmax(-1);
}

bool packed_bfloat16(const SamplingOptions& options) {
  return options.bfloat16 && options.packed_weights && packed_bfloat16_available();
}

std::string products_path(const SamplingOptions& options) {
  if (!options.bfloat16) return options.packed_weights ? "float32 packed" : "float32 aten";
  return packed_bfloat16(options) ? "bfloat16 packed" : "bfloat16 autocast";
}

std::vector<Generated> generate(MeshLM& model, const Tokenizer& tokenizer, const torch::Tensor& prefix,
                                const SamplingOptions& options) {
  torch::NoGradGuard no_grad;
  // Packed bfloat16 weights halve the bytes a step reads and double the
  // products a cycle against float32 (docs/evaluation.md), where autocast's
  // ATen products convert the weights at every call; packing pays once per
  // generation.
  const bool bfloat16_weights = packed_bfloat16(options);
  AutocastScope autocast(options.bfloat16 && !bfloat16_weights);
  PackedWeightsScope packed(*model->transformer, options.packed_weights && (!options.bfloat16 || bfloat16_weights),
                            bfloat16_weights ? torch::kBFloat16 : torch::kFloat32);
  const int64_t batch = prefix.size(0);
  const int vocab = model->vocab_size();
  MESHLM_CHECK(tokenizer.alphabet_size() + kTokenShift == vocab,
               "tokenizer '" << tokenizer.name() << "' has " << tokenizer.alphabet_size() << " tokens, the model "
                             << vocab - kTokenShift << " (trained with another tokenizer or bin count?)");
  const int positions = model->config().max_mesh_tokens() - 2;  // bos and the prefix take the rest
  MESHLM_CHECK(options.max_tokens <= positions, "--max-tokens " << options.max_tokens << " is beyond the model's positions: "
                                                                 << "at most " << positions << " mesh tokens");
  const int limit = options.max_tokens > 0 ? options.max_tokens : positions;

  MESHLM_CHECK(options.row_seeds.empty() || static_cast<int64_t>(options.row_seeds.size()) == batch,
               "generate: " << options.row_seeds.size() << " row seeds for a batch of " << batch);
  std::vector<Generated> out(batch);
  std::vector<std::unique_ptr<GrammarState>> grammar(batch);
  std::vector<std::size_t> last_end(batch, 0);  // tokens kept if cut back
  // One generator per row, seeded seed + row: a row samples the same tokens
  // whatever else shares its batch (up to rounding in the logits).
  std::vector<torch::Generator> gens;
  for (int64_t b = 0; b < batch; ++b) {
    grammar[b] = tokenizer.grammar();
    gens.push_back(at::detail::createCPUGenerator(
        options.row_seeds.empty() ? options.seed + static_cast<std::uint64_t>(b) : options.row_seeds[static_cast<std::size_t>(b)]));
  }
  std::vector<int64_t> active(batch);  // original row of each row still generating
  for (int64_t b = 0; b < batch; ++b) active[b] = b;

  DecoderState state(model, prefix, options.use_cache, options.kv_bfloat16 || bfloat16_weights);
  torch::Tensor logits = state.advance(torch::full({batch}, kBos, torch::kLong), torch::full({batch}, kBos, torch::kLong));
  std::vector<char> allowed;
  for (int step = 0; step < limit && !active.empty(); ++step) {
    const auto rows = static_cast<int64_t>(active.size());
    torch::Tensor mask = torch::zeros({rows, vocab}, torch::kBool);
    auto m = mask.accessor<bool, 2>();
    for (int64_t a = 0; a < rows; ++a) fill_mask(m[a], grammar[active[a]].get(), options.use_grammar, vocab, &allowed);
    if (step < options.min_tokens)
      for (int64_t a = 0; a < rows; ++a) m[a][kEos] = false;
    torch::Tensor scores = logits.to(torch::kFloat32).masked_fill(mask.logical_not(), -std::numeric_limits<float>::infinity());
    torch::Tensor next;
    if (options.greedy) {
      next = scores.argmax(-1);
    } else {
      const torch::Tensor probs = sampling_probabilities(scores, options.temperature, options.top_k, options.top_p);
      std::vector<torch::Generator*> row_gens;
      for (int64_t b : active) row_gens.push_back(&gens[b]);
      next = sample_rows(probs, row_gens);
    }
    auto chosen = next.accessor<int64_t, 1>();
    torch::Tensor roles = torch::empty({rows}, torch::kLong);
    auto r = roles.accessor<int64_t, 1>();
    std::vector<int64_t> keep;  // positions in this step's rows that go on
    for (int64_t a = 0; a < rows; ++a) {
      const int64_t b = active[a];
      ++out[b].steps;
      const int token = static_cast<int>(chosen[a]);
      if (token == kEos) {
        out[b].status = GenerationStatus::kEos;
        continue;
      }
      const int raw = token - kTokenShift;
      // Masked tokens cannot be chosen, so the mask is the grammar's answer;
      // without masking the grammar is asked.
      bool ok = raw >= 0 && raw < vocab - kTokenShift;
      if (ok && !options.use_grammar) {
        grammar[b]->allowed(&allowed);
        ok = allowed[raw] != 0;
      } else if (ok) {
        ok = m[a][token];
      }
      out[b].tokens.push_back(raw);
      if (!ok) {
        out[b].status = GenerationStatus::kInvalidToken;
        continue;
      }
      r[a] = grammar[b]->role_of(raw);
      grammar[b]->advance(raw);
      if (grammar[b]->can_end()) last_end[b] = out[b].tokens.size();
      keep.push_back(a);
    }
    if (keep.empty()) {
      active.clear();
      break;
    }
    if (static_cast<int64_t>(keep.size()) < rows) {
      const torch::Tensor kept = torch::tensor(keep, torch::kLong);
      state.keep(kept);
      next = next.index_select(0, kept);
      roles = roles.index_select(0, kept);
      std::vector<int64_t> still;
      for (int64_t a : keep) still.push_back(active[a]);
      active = std::move(still);
    }
    logits = state.advance(next, roles);
  }
  for (int64_t b : active) {
    out[b].status = GenerationStatus::kLengthLimit;
    out[b].tokens.resize(last_end[b]);
  }
  return out;
}

}  // namespace meshlm
