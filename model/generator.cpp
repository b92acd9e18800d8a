#include "model/generator.hpp"

#include <limits>
#include <memory>

#include <ATen/CPUGeneratorImpl.h>

#include "core/error.hpp"
#include "model/autocast.hpp"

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

// Keeps the k largest logits and the smallest set whose probability reaches p.
torch::Tensor filter_logits(torch::Tensor logits, int top_k, double top_p) {
  const double neg_inf = -std::numeric_limits<double>::infinity();
  if (top_k > 0 && top_k < logits.size(-1)) {
    const torch::Tensor kth = std::get<0>(logits.topk(top_k, -1)).index({torch::indexing::Slice(), -1}).unsqueeze(-1);
    logits = logits.masked_fill(logits < kth, neg_inf);
  }
  if (top_p < 1.0) {
    auto [sorted, order] = logits.sort(-1, /*descending=*/true);
    const torch::Tensor cumulative = sorted.softmax(-1).cumsum(-1);
    // Drop a token when the ones before it already reach p (the first stays).
    torch::Tensor drop = (cumulative - sorted.softmax(-1)) >= top_p;
    logits = logits.scatter(-1, order, sorted.masked_fill(drop, neg_inf));
  }
  return logits;
}

// Logits of the last position by running everything again (no cache): the
// baseline the cache is measured against.
torch::Tensor recompute_last(MeshLM& model, const torch::Tensor& prefix, const std::vector<torch::Tensor>& tokens,
                             const std::vector<torch::Tensor>& roles) {
  OptDecoder& decoder = model->transformer->model->decoder;
  const int64_t b = prefix.size(0), p = prefix.size(1), l = static_cast<int64_t>(tokens.size());
  torch::Tensor x = prefix;
  if (l > 0) x = torch::cat({prefix, decoder->embed(torch::stack(tokens, 1), torch::stack(roles, 1))}, 1);
  const torch::Tensor segment = torch::cat({torch::zeros({b, p}, torch::kLong), torch::ones({b, l}, torch::kLong)}, 1);
  const torch::Tensor positions = torch::arange(p + l, torch::kLong).unsqueeze(0).expand({b, p + l});
  const torch::Tensor h = decoder->forward(x, segment, positions, {}, nullptr);
  return model->transformer->lm_head(h.index({torch::indexing::Slice(), -1}));
}

}  // namespace

std::vector<Generated> generate(MeshLM& model, const Tokenizer& tokenizer, const torch::Tensor& prefix,
                                const SamplingOptions& options) {
  torch::NoGradGuard no_grad;
  AutocastScope autocast(options.bfloat16);
  const int64_t batch = prefix.size(0);
  const int vocab = model->vocab_size();
  MESHLM_CHECK(tokenizer.alphabet_size() + kTokenShift == vocab,
               "tokenizer '" << tokenizer.name() << "' has " << tokenizer.alphabet_size() << " tokens, the model "
                             << vocab - kTokenShift << " (trained with another tokenizer or bin count?)");
  const int limit = options.max_tokens > 0 ? options.max_tokens : model->config().max_mesh_tokens() - 2;
  torch::Generator gen = at::detail::createCPUGenerator(options.seed);

  std::vector<Generated> out(batch);
  std::vector<std::unique_ptr<GrammarState>> grammar(batch);
  std::vector<std::size_t> last_end(batch, 0);  // tokens kept if cut back
  std::vector<bool> done(batch, false);
  for (auto& g : grammar) g = tokenizer.grammar();

  KVCache cache;
  std::vector<torch::Tensor> history_tokens, history_roles;
  auto advance_model = [&](const torch::Tensor& tokens, const torch::Tensor& roles) {
    if (options.use_cache) return model->step(tokens, roles, &cache);
    history_tokens.push_back(tokens);
    history_roles.push_back(roles);
    return recompute_last(model, prefix, history_tokens, history_roles);
  };
  if (options.use_cache) model->start(prefix, &cache);  // its logits predict bos, which is forced
  torch::Tensor logits = advance_model(torch::full({batch}, kBos, torch::kLong), torch::full({batch}, kBos, torch::kLong));

  std::vector<char> allowed;
  for (int step = 0; step < limit; ++step) {
    // Mask: grammar tokens shifted by 3; eos where the grammar may end.
    torch::Tensor mask = torch::zeros({batch, vocab}, torch::kBool);
    auto m = mask.accessor<bool, 2>();
    for (int64_t b = 0; b < batch; ++b) {
      if (done[b]) {
        m[b][kPad] = true;
        continue;
      }
      if (options.use_grammar) {
        grammar[b]->allowed(&allowed);
        for (std::size_t t = 0; t < allowed.size(); ++t) m[b][t + kTokenShift] = allowed[t] != 0;
        m[b][kEos] = grammar[b]->can_end();
      } else {
        for (int t = kTokenShift; t < vocab; ++t) m[b][t] = true;
        m[b][kEos] = true;
      }
    }
    torch::Tensor scores = logits.to(torch::kFloat32).masked_fill(mask.logical_not(), -std::numeric_limits<float>::infinity());
    torch::Tensor next;
    if (options.greedy) {
      next = scores.argmax(-1);
    } else {
      scores = filter_logits(scores / options.temperature, options.top_k, options.top_p);
      next = torch::multinomial(scores.softmax(-1), 1, false, gen).squeeze(-1);
    }
    auto chosen = next.accessor<int64_t, 1>();
    torch::Tensor roles = torch::full({batch}, kPad, torch::kLong);
    auto r = roles.accessor<int64_t, 1>();
    bool all_done = true;
    for (int64_t b = 0; b < batch; ++b) {
      if (done[b]) continue;
      ++out[b].steps;
      const int token = static_cast<int>(chosen[b]);
      if (token == kEos) {
        out[b].status = GenerationStatus::kEos;
        done[b] = true;
        r[b] = kEos;
        continue;
      }
      const int raw = token - kTokenShift;
      grammar[b]->allowed(&allowed);
      if (raw < 0 || raw >= static_cast<int>(allowed.size()) || !allowed[raw]) {
        out[b].status = GenerationStatus::kInvalidToken;
        out[b].tokens.push_back(raw);
        done[b] = true;
        continue;
      }
      r[b] = grammar[b]->role_of(raw);
      grammar[b]->advance(raw);
      out[b].tokens.push_back(raw);
      if (grammar[b]->can_end()) last_end[b] = out[b].tokens.size();
      all_done = false;
    }
    if (all_done) break;
    logits = advance_model(next.masked_fill(mask.index({torch::indexing::Slice(), kPad}), kPad), roles);
  }
  for (int64_t b = 0; b < batch; ++b) {
    if (!done[b]) {
      out[b].status = GenerationStatus::kLengthLimit;
      out[b].tokens.resize(last_end[b]);
    }
  }
  return out;
}

}  // namespace meshlm
