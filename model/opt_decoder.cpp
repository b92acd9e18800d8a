#include "model/opt_decoder.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "model/attention.hpp"
#include "model/decode_attention.hpp"

namespace meshlm {

namespace nn = torch::nn;

OptAttentionImpl::OptAttentionImpl(int hidden, int heads, double dropout, bool fused)
    : heads_(heads), dropout_(dropout), fused_(fused) {
  q_proj = register_module("q_proj", nn::Linear(hidden, hidden));
  k_proj = register_module("k_proj", nn::Linear(hidden, hidden));
  v_proj = register_module("v_proj", nn::Linear(hidden, hidden));
  out_proj = register_module("out_proj", nn::Linear(hidden, hidden));
}

torch::Tensor OptAttentionImpl::forward(const torch::Tensor& x, const torch::Tensor& key_mask, LayerCache* cache,
                                        const torch::Tensor& sample_ids) {
  const int64_t b = x.size(0), t = x.size(1), hidden = x.size(2), d = hidden / heads_;
  // OPT scales the query projection by head_dim^-0.5 before the product.
  torch::Tensor q = split_heads(run_linear(q_proj, packed_q_, x) * (1.0 / std::sqrt(static_cast<double>(d))));
  torch::Tensor k = split_heads(run_linear(k_proj, packed_k_, x));
  torch::Tensor v = split_heads(run_linear(v_proj, packed_v_, x));
  if (cache && cache->shares_rows() && t == 1) {
    cache->store(k, v);
    // A decode step of rows sharing a prefix reads it once for all of them.
    const torch::Tensor own_k = cache->own_keys(), own_v = cache->own_values();
    if (decode_attention_applies(q, own_k, own_v)) {
      const torch::Tensor out =
          decode_attention_shared(q, cache->shared_keys(), cache->shared_values(), cache->shared_of(), own_k, own_v);
      return run_linear(out_proj, packed_out_, out.transpose(1, 2).reshape({b, t, hidden}));
    }
    std::tie(k, v) = cache->positions();
  } else if (cache) {
    std::tie(k, v) = cache->append(k, v);
  }
  AttentionOptions opt;
  opt.causal = true;
  opt.key_mask = key_mask;
  opt.sample_ids = sample_ids;
  opt.dropout = dropout_;
  opt.training = is_training();
  opt.fused = fused_;
  torch::Tensor out = attention(q, k, v, opt).transpose(1, 2).reshape({b, t, hidden});
  return run_linear(out_proj, packed_out_, out);
}

void OptAttentionImpl::store_keys(const torch::Tensor& x, LayerCache* cache) {
  cache->store(split_heads(run_linear(k_proj, packed_k_, x)), split_heads(run_linear(v_proj, packed_v_, x)));
}

torch::Tensor OptAttentionImpl::split_heads(const torch::Tensor& y) const {
  return y.view({y.size(0), y.size(1), heads_, y.size(2) / heads_}).transpose(1, 2);
}

void OptAttentionImpl::set_packed(bool on, torch::ScalarType type) {
  packed_q_ = pack_linear_if(on, q_proj, type);
  packed_k_ = pack_linear_if(on, k_proj, type);
  packed_v_ = pack_linear_if(on, v_proj, type);
  packed_out_ = pack_linear_if(on, out_proj, type);
}

OptLayerImpl::OptLayerImpl(const DecoderConfig& c) : pre_ln_(c.pre_layer_norm), dropout_(c.dropout) {
  self_attn = register_module("self_attn", OptAttention(c.hidden, c.heads, c.attention_dropout, c.attention == "fused"));
  self_attn_layer_norm = register_module("self_attn_layer_norm", nn::LayerNorm(nn::LayerNormOptions({c.hidden})));
  fc1 = register_module("fc1", nn::Linear(c.hidden, c.ffn));
  fc2 = register_module("fc2", nn::Linear(c.ffn, c.hidden));
  final_layer_norm = register_module("final_layer_norm", nn::LayerNorm(nn::LayerNormOptions({c.hidden})));
}

torch::Tensor OptLayerImpl::forward(torch::Tensor x, const torch::Tensor& key_mask, LayerCache* cache,
                                    const torch::Tensor& sample_ids) {
  torch::Tensor h = pre_ln_ ? self_attn_layer_norm(x) : x;
  h = torch::dropout(self_attn(h, key_mask, cache, sample_ids), dropout_, is_training());
  x = x + h;
  if (!pre_ln_) x = self_attn_layer_norm(x);
  h = pre_ln_ ? final_layer_norm(x) : x;
  h = torch::dropout(run_linear(fc2, packed_fc2_, torch::relu(run_linear(fc1, packed_fc1_, h))), dropout_, is_training());
  x = x + h;
  if (!pre_ln_) x = final_layer_norm(x);
  return x;
}

void OptLayerImpl::store_keys(const torch::Tensor& x, LayerCache* cache) {
  self_attn->store_keys(pre_ln_ ? self_attn_layer_norm(x) : x, cache);
}

void OptLayerImpl::set_packed(bool on, torch::ScalarType type) {
  self_attn->set_packed(on, type);
  packed_fc1_ = pack_linear_if(on, fc1, type);
  packed_fc2_ = pack_linear_if(on, fc2, type);
}

void OptDecoderImpl::set_packed(bool on, torch::ScalarType type) {
  for (std::size_t i = 0; i < layers->size(); ++i) layers[i]->as<OptLayer>()->set_packed(on, type);
}

OptDecoderImpl::OptDecoderImpl(const DecoderConfig& c, int vocab_size, int num_roles, int max_positions)
    : hidden_(c.hidden), pre_ln_(c.pre_layer_norm), dropout_(c.dropout) {
  embed_tokens = register_module("embed_tokens", nn::Embedding(nn::EmbeddingOptions(vocab_size, c.hidden).padding_idx(2)));
  // OPT keeps two extra rows: positions are looked up at index + 2.
  embed_positions = register_module("embed_positions", nn::Embedding(max_positions + 2, c.hidden));
  token_embed_positions = register_module("token_embed_positions", nn::Embedding(num_roles, c.hidden));
  cond_embed = register_module("cond_embed", nn::Embedding(2, c.hidden));
  layers = register_module("layers", nn::ModuleList());
  for (int i = 0; i < c.layers; ++i) layers->push_back(OptLayer(c));
  if (pre_ln_) final_layer_norm = register_module("final_layer_norm", nn::LayerNorm(nn::LayerNormOptions({c.hidden})));
}

torch::Tensor OptDecoderImpl::embed(const torch::Tensor& tokens, const torch::Tensor& roles) {
  return embed_tokens(tokens) + token_embed_positions(roles);
}

torch::Tensor OptDecoderImpl::with_embeddings(const torch::Tensor& x, const torch::Tensor& segment,
                                              const torch::Tensor& positions) {
  return x + cond_embed(segment) + embed_positions(positions + 2);
}

void OptDecoderImpl::size_cache(KVCache* cache) const {
  if (!cache || !cache->layers.empty()) return;
  cache->layers.resize(layers->size());
  for (LayerCache& l : cache->layers) l.set_bfloat16(cache->bfloat16);
}

torch::Tensor OptDecoderImpl::forward(torch::Tensor x, const torch::Tensor& segment, const torch::Tensor& positions,
                                      const torch::Tensor& key_mask, KVCache* cache, const torch::Tensor& sample_ids) {
  size_cache(cache);
  x = with_embeddings(x, segment, positions);
  for (std::size_t i = 0; i < layers->size(); ++i)
    x = layers[i]->as<OptLayer>()->forward(x, key_mask, cache ? &cache->layers[i] : nullptr, sample_ids);
  if (pre_ln_) x = final_layer_norm(x);
  return x;
}

void OptDecoderImpl::prefill(torch::Tensor x, const torch::Tensor& segment, const torch::Tensor& positions, KVCache* cache) {
  size_cache(cache);
  x = with_embeddings(x, segment, positions);
  const std::size_t last = layers->size() - 1;
  for (std::size_t i = 0; i < last; ++i) x = layers[i]->as<OptLayer>()->forward(x, {}, &cache->layers[i]);
  layers[last]->as<OptLayer>()->store_keys(x, &cache->layers[last]);
}

}  // namespace meshlm
