#include "model/mesh_lm.hpp"

#include <algorithm>

#include "core/error.hpp"
#include "model/autocast.hpp"

namespace meshlm {

namespace nn = torch::nn;
using torch::indexing::Slice;

TokenBatch make_token_batch(const std::vector<Encoded>& sequences) {
  std::size_t longest = 0;
  for (const auto& s : sequences) longest = std::max(longest, s.tokens.size());
  const int64_t b = static_cast<int64_t>(sequences.size()), l = static_cast<int64_t>(longest) + 2;
  TokenBatch out;
  out.tokens = torch::full({b, l}, kPad, torch::kLong);
  out.roles = torch::full({b, l}, kPad, torch::kLong);
  out.mask = torch::zeros({b, l}, torch::kBool);
  auto tok = out.tokens.accessor<int64_t, 2>();
  auto rol = out.roles.accessor<int64_t, 2>();
  auto msk = out.mask.accessor<bool, 2>();
  for (int64_t i = 0; i < b; ++i) {
    const Encoded& s = sequences[i];
    MESHLM_CHECK(s.tokens.size() == s.roles.size(), "sequence " << i << ": tokens and roles differ in length");
    tok[i][0] = kBos;
    rol[i][0] = kBos;
    const int64_t n = static_cast<int64_t>(s.tokens.size());
    for (int64_t j = 0; j < n; ++j) {
      tok[i][j + 1] = s.tokens[j] + kTokenShift;
      rol[i][j + 1] = s.roles[j];
    }
    tok[i][n + 1] = kEos;
    rol[i][n + 1] = kEos;
    for (int64_t j = 0; j < n + 2; ++j) msk[i][j] = true;
  }
  return out;
}

PackedTokens make_packed_tokens(const std::vector<Encoded>& sequences) {
  PackedTokens out;
  int64_t total = 0;
  for (const auto& s : sequences) {
    MESHLM_CHECK(s.tokens.size() == s.roles.size(), "a sequence's tokens and roles differ in length");
    out.lengths.push_back(static_cast<int64_t>(s.tokens.size()) + 2);
    total += out.lengths.back();
  }
  out.tokens = torch::empty({total}, torch::kLong);
  out.roles = torch::empty({total}, torch::kLong);
  int64_t* tok = out.tokens.data_ptr<int64_t>();
  int64_t* rol = out.roles.data_ptr<int64_t>();
  int64_t at = 0;
  for (const auto& s : sequences) {
    tok[at] = rol[at] = kBos;
    ++at;
    for (std::size_t j = 0; j < s.tokens.size(); ++j, ++at) {
      tok[at] = s.tokens[j] + kTokenShift;
      rol[at] = s.roles[j];
    }
    tok[at] = rol[at] = kEos;
    ++at;
  }
  return out;
}

MeshLMImpl::MeshLMImpl(const ModelConfig& config) : config_(config) {
  config_.validate();
  const auto tokenizer = make_tokenizer(config.tokenizer, config.tokenizer_options());
  vocab_size_ = tokenizer->alphabet_size() + kTokenShift;
  num_roles_ = tokenizer->num_roles();
  const int hidden = config.decoder.hidden, width = config.encoder.width;
  transformer = register_module("transformer", OptCausalLM(config.decoder, vocab_size_, num_roles_, config.max_positions()));
  point_encoder = register_module("point_encoder", PointEncoder(config.encoder));
  cond_head_proj = register_module("cond_head_proj", nn::Linear(width, hidden));
  cond_proj = register_module("cond_proj", nn::Linear(2 * width, hidden));
  if (config.face_count_condition)
    face_count_embed = register_module("face_count_embed", nn::Embedding(config.max_faces + 1, hidden));
  if (config.has_reference()) reference_embed = register_module("reference_embed", nn::Embedding(1, hidden));
  if (!config.encoder.trainable)
    for (auto& p : point_encoder->parameters()) p.set_requires_grad(false);
}

torch::Tensor MeshLMImpl::encode_prefix(const torch::Tensor& points, const torch::Tensor& face_ids) {
  MESHLM_CHECK(points.dim() == 3 && points.size(2) == 6, "points must be (B, P, 6), got " << points.sizes());
  ShapePerceiver& shape = point_encoder->shape();
  torch::Tensor features;
  torch::Tensor shape_latents;
  {
    // A frozen encoder needs no graph (the reference runs it under no_grad).
    std::unique_ptr<torch::NoGradGuard> guard;
    if (!config_.encoder.trainable) guard = std::make_unique<torch::NoGradGuard>();
    AutocastOff float32;  // LibTorch 1.13's layer norm refuses bfloat16 input with float32 weights
    features = shape->encode_latents(points);
    shape_latents = shape->to_shape_latents(features.index({Slice(), Slice(1)}));
  }
  torch::Tensor head = cond_head_proj(features.index({Slice(), Slice(0, 1)}));
  torch::Tensor rest = cond_proj(torch::cat({features.index({Slice(), Slice(1)}), shape_latents}, -1));
  torch::Tensor prefix = torch::cat({head, rest}, 1);
  if (config_.face_count_condition) {
    torch::Tensor ids = face_ids.defined() ? face_ids
                                           : torch::full({points.size(0)}, config_.max_faces, torch::kLong);
    prefix = torch::cat({prefix, face_count_embed(ids).unsqueeze(1)}, 1);
  }
  return prefix;
}

torch::Tensor MeshLMImpl::decoder_logits(torch::Tensor x, const torch::Tensor& segment, const torch::Tensor& positions,
                                         const torch::Tensor& key_mask, KVCache* cache) {
  return transformer->logits(transformer->model->decoder->forward(x, segment, positions, key_mask, cache));
}

LossOutput MeshLMImpl::forward(const torch::Tensor& points, const TokenBatch& batch, const torch::Tensor& face_ids) {
  MESHLM_CHECK(!config_.has_reference(), "model.reference: nearest trains and scores packed samples (train.pack: true)");
  const torch::Tensor prefix = encode_prefix(points, face_ids);
  const int64_t b = prefix.size(0), p = prefix.size(1), l = batch.tokens.size(1);
  MESHLM_CHECK(p + l <= config_.max_positions(), "sequence of " << l << " tokens after a prefix of " << p
                                                                << " exceeds max positions " << config_.max_positions());
  OptDecoder& decoder = transformer->model->decoder;
  const torch::Tensor x = torch::cat({prefix, decoder->embed(batch.tokens, batch.roles)}, 1);
  const torch::Tensor segment = torch::cat({torch::zeros({b, p}, torch::kLong), torch::ones({b, l}, torch::kLong)}, 1);
  const torch::Tensor mask = torch::cat({torch::ones({b, p}, torch::kBool), batch.mask}, 1);
  // OPT's positions: the running count of real positions, -1 at padding.
  const torch::Tensor positions = mask.to(torch::kLong).cumsum(1) * mask.to(torch::kLong) - 1;
  const torch::Tensor logits = decoder_logits(x, segment, positions, mask, nullptr).index({Slice(), Slice(p - 1, p - 1 + l)});
  const torch::Tensor targets = batch.tokens.masked_fill(batch.mask.logical_not(), -100);
  return token_loss(logits, targets, batch.mask.sum().item<int64_t>());
}

LossOutput MeshLMImpl::token_loss(torch::Tensor logits, const torch::Tensor& targets, int64_t tokens) const {
  LossOutput out;
  out.logits = logits;
  torch::Tensor flat = logits.reshape({targets.numel(), -1});
  if (flat.scalar_type() == torch::kBFloat16) flat = flat.to(torch::kFloat32);  // the loss in float32 under autocast
  out.loss = torch::nn::functional::cross_entropy(flat, targets.reshape({-1}),
                                                  torch::nn::functional::CrossEntropyFuncOptions().ignore_index(-100));
  out.tokens = tokens;
  return out;
}

torch::Tensor MeshLMImpl::reference_prefix(const torch::Tensor& prefix, const Encoded& reference) {
  MESHLM_CHECK(config_.has_reference(), "a reference for a model without model.reference");
  const int64_t length = static_cast<int64_t>(reference.tokens.size()) + 2;
  MESHLM_CHECK(length <= config_.reference_positions(),
               "a reference of " << reference.tokens.size() << " tokens does not fit the model's " << config_.reference_positions() - 2
                                 << " reference positions (model.max_faces, model.max_seq_ratio): choose a smaller reference");
  const PackedTokens packed = make_packed_tokens({reference});
  const torch::Tensor embedded = transformer->model->decoder->embed(packed.tokens.unsqueeze(0), packed.roles.unsqueeze(0)) +
                                 reference_embed->weight;
  return torch::cat({prefix, embedded.to(prefix.scalar_type())}, 1);
}

LossOutput MeshLMImpl::forward_packed(const torch::Tensor& points, const PackedTokens& packed, const torch::Tensor& face_ids,
                                      const std::vector<Encoded>& references) {
  const torch::Tensor prefix = encode_prefix(points, face_ids);
  const int64_t n = prefix.size(0);
  MESHLM_CHECK(n == static_cast<int64_t>(packed.lengths.size()),
               n << " point clouds for " << packed.lengths.size() << " packed sequences");
  MESHLM_CHECK(config_.has_reference() ? static_cast<int64_t>(references.size()) == n : references.empty(),
               (config_.has_reference() ? "model.reference: nearest needs a reference per sample, got "
                                        : "references for a model without model.reference: ")
                   << references.size() << " for " << n << " samples");
  OptDecoder& decoder = transformer->model->decoder;
  const torch::Tensor embedded = decoder->embed(packed.tokens.unsqueeze(0), packed.roles.unsqueeze(0));
  // Row layout, per sample: its prefix (and reference), then its bos, tokens, eos.
  std::vector<torch::Tensor> pieces;
  std::vector<int64_t> segment, positions, sample_ids, predicting;
  int64_t token_at = 0, row_at = 0;
  for (int64_t s = 0; s < n; ++s) {
    const int64_t l = packed.lengths[s];
    torch::Tensor head = prefix.narrow(0, s, 1);
    if (!references.empty()) head = reference_prefix(head, references[static_cast<std::size_t>(s)]);
    const int64_t p = head.size(1);
    const int64_t start = config_.target_start(p);
    MESHLM_CHECK(start + l <= config_.max_positions(), "sequence of " << l << " tokens after a prefix of " << p
                                                                      << " exceeds max positions " << config_.max_positions());
    pieces.push_back(head);
    pieces.push_back(embedded.narrow(1, token_at, l));
    for (int64_t j = 0; j < p + l; ++j) {
      segment.push_back(j < p ? 0 : 1);
      positions.push_back(j < p ? j : start + j - p);
      sample_ids.push_back(s);
    }
    // Position j predicts the token at j + 1: the last prefix position predicts bos.
    for (int64_t j = 0; j < l; ++j) predicting.push_back(row_at + p - 1 + j);
    token_at += l;
    row_at += p + l;
  }
  auto row = [](const std::vector<int64_t>& v) { return torch::tensor(v, torch::kLong).unsqueeze(0); };
  const torch::Tensor hidden = decoder->forward(torch::cat(pieces, 1), row(segment), row(positions), {}, nullptr, row(sample_ids));
  // The LM head only where a token is predicted.
  const torch::Tensor logits = transformer->logits(hidden.index_select(1, torch::tensor(predicting, torch::kLong)));
  return token_loss(logits, packed.tokens, packed.tokens.numel());
}

namespace {
// The prefix's segment (0) and positions (0..P-1), and the cache's shift.
std::pair<torch::Tensor, torch::Tensor> prefix_positions(const torch::Tensor& prefix, const ModelConfig& config,
                                                         KVCache* cache) {
  const int64_t b = prefix.size(0), p = prefix.size(1);
  cache->position_shift = p - config.target_start(p);
  return {torch::zeros({b, p}, torch::kLong), torch::arange(p, torch::kLong).unsqueeze(0).expand({b, p})};
}
}  // namespace

torch::Tensor MeshLMImpl::start(const torch::Tensor& prefix, KVCache* cache) {
  const auto [segment, positions] = prefix_positions(prefix, config_, cache);
  return decoder_logits(prefix, segment, positions, {}, cache).index({Slice(), -1});
}

void MeshLMImpl::prefill(const torch::Tensor& prefix, KVCache* cache) {
  const auto [segment, positions] = prefix_positions(prefix, config_, cache);
  transformer->model->decoder->prefill(prefix, segment, positions, cache);
}

torch::Tensor MeshLMImpl::step(const torch::Tensor& tokens, const torch::Tensor& roles, KVCache* cache) {
  const int64_t b = tokens.size(0);
  OptDecoder& decoder = transformer->model->decoder;
  const int64_t position = cache->length() - cache->position_shift;
  MESHLM_CHECK(position < config_.max_positions(), "generation reached max positions " << config_.max_positions());
  const torch::Tensor x = decoder->embed(tokens.view({b, 1}), roles.view({b, 1}));
  const torch::Tensor segment = torch::ones({b, 1}, torch::kLong);
  const torch::Tensor positions = torch::full({b, 1}, position, torch::kLong);
  return decoder_logits(x, segment, positions, {}, cache).index({Slice(), 0});
}

torch::Tensor MeshLMImpl::face_count_ids(const std::vector<int>& counts, bool training, torch::Generator gen) const {
  std::vector<int64_t> ids(counts.size());
  for (std::size_t i = 0; i < counts.size(); ++i) {
    double c = counts[i];
    if (training) {
      if (torch::rand({1}, gen).item<double>() < config_.face_count_drop_prob) {
        ids[i] = config_.max_faces;
        continue;
      }
      c *= 1.0 + config_.face_count_noise * torch::randn({1}, gen).item<double>();
    }
    ids[i] = std::clamp<int64_t>(static_cast<int64_t>(std::nearbyint(c)), 1, config_.max_faces - 1);
  }
  return torch::tensor(ids, torch::kLong);
}

}  // namespace meshlm
