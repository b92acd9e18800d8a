// The OPT decoder as MeshAnything V2 uses it, with its parameter names:
// token + role ("token_embed_positions") + segment ("cond_embed") + learned
// position embeddings (OPT's offset of 2), ReLU blocks, pre- or post-LN.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "model/kv_cache.hpp"
#include "model/model_config.hpp"
#include "model/packed_linear.hpp"

namespace meshlm {

class OptAttentionImpl : public torch::nn::Module {
 public:
  OptAttentionImpl(int hidden, int heads, double dropout, bool fused);
  // x: (B, T, hidden). With a cache, appends this step's keys and values.
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& key_mask, LayerCache* cache,
                        const torch::Tensor& sample_ids = {});
  // Only the keys and values of x, stored in the cache.
  void store_keys(const torch::Tensor& x, LayerCache* cache);
  // Packed snapshots of the projections (weights as `type`), used without
  // gradients (set_packed(false) drops them).
  void set_packed(bool on, torch::ScalarType type = torch::kFloat32);

 private:
  // (B, T, hidden) -> (B, heads, T, hidden / heads), a view.
  torch::Tensor split_heads(const torch::Tensor& y) const;

  int heads_;
  double dropout_;
  bool fused_;
  torch::nn::Linear q_proj{nullptr}, k_proj{nullptr}, v_proj{nullptr}, out_proj{nullptr};
  std::shared_ptr<const PackedLinear> packed_q_, packed_k_, packed_v_, packed_out_;
};
TORCH_MODULE(OptAttention);

class OptLayerImpl : public torch::nn::Module {
 public:
  OptLayerImpl(const DecoderConfig& c);
  torch::Tensor forward(torch::Tensor x, const torch::Tensor& key_mask, LayerCache* cache,
                        const torch::Tensor& sample_ids = {});
  // What forward stores in the cache, and nothing else.
  void store_keys(const torch::Tensor& x, LayerCache* cache);
  void set_packed(bool on, torch::ScalarType type = torch::kFloat32);

 private:
  bool pre_ln_;
  double dropout_;
  OptAttention self_attn{nullptr};
  torch::nn::LayerNorm self_attn_layer_norm{nullptr}, final_layer_norm{nullptr};
  torch::nn::Linear fc1{nullptr}, fc2{nullptr};
  std::shared_ptr<const PackedLinear> packed_fc1_, packed_fc2_;
};
TORCH_MODULE(OptLayer);

class OptDecoderImpl : public torch::nn::Module {
 public:
  OptDecoderImpl(const DecoderConfig& c, int vocab_size, int num_roles, int max_positions);

  // Embeddings of mesh tokens: token + role (the segment and position
  // embeddings are added in forward, for prefix and tokens alike).
  torch::Tensor embed(const torch::Tensor& tokens, const torch::Tensor& roles);

  // x: (B, T, hidden) already embedded; segment: (B, T) 0 prefix / 1 tokens;
  // key_mask: (B, T_total) true for real positions, covering the cache too;
  // positions: (B, T) 0-based. Returns the final hidden states.
  // sample_ids: (B, T) for rows of packed samples (attention stays inside
  // each), undefined otherwise.
  torch::Tensor forward(torch::Tensor x, const torch::Tensor& segment, const torch::Tensor& positions,
                        const torch::Tensor& key_mask, KVCache* cache, const torch::Tensor& sample_ids = {});
  // Fills `cache` as forward would and returns nothing: the last layer
  // computes only its keys and values, skipping its query, output and MLP
  // products (7% of opt-125m's prefill) and the final layer norm.
  void prefill(torch::Tensor x, const torch::Tensor& segment, const torch::Tensor& positions, KVCache* cache);

  int hidden() const { return hidden_; }
  void set_packed(bool on, torch::ScalarType type = torch::kFloat32);

 private:
  // x plus its segment and position embeddings.
  torch::Tensor with_embeddings(const torch::Tensor& x, const torch::Tensor& segment, const torch::Tensor& positions);
  // An empty cache gets one LayerCache per layer, in the cache's storage type.
  void size_cache(KVCache* cache) const;

  int hidden_;
  bool pre_ln_;
  double dropout_;
  torch::nn::Embedding embed_tokens{nullptr}, embed_positions{nullptr}, token_embed_positions{nullptr},
      cond_embed{nullptr};
  torch::nn::ModuleList layers;
  torch::nn::LayerNorm final_layer_norm{nullptr};
};
TORCH_MODULE(OptDecoder);

// Holders that give the parameters the official checkpoint's names:
// transformer.model.decoder.* and transformer.lm_head.weight.
struct OptModelImpl : torch::nn::Module {
  OptModelImpl(const DecoderConfig& c, int vocab_size, int num_roles, int max_positions)
      : decoder(register_module("decoder", OptDecoder(c, vocab_size, num_roles, max_positions))) {}
  OptDecoder decoder;
};
TORCH_MODULE(OptModel);

struct OptCausalLMImpl : torch::nn::Module {
  OptCausalLMImpl(const DecoderConfig& c, int vocab_size, int num_roles, int max_positions)
      : model(register_module("model", OptModel(c, vocab_size, num_roles, max_positions))),
        lm_head(register_module("lm_head", torch::nn::Linear(torch::nn::LinearOptions(c.hidden, vocab_size).bias(false)))) {}
  OptModel model;
  torch::nn::Linear lm_head;
  // Logits of hidden states h (..., hidden), through the packed head when set.
  torch::Tensor logits(const torch::Tensor& h) { return run_linear(lm_head, packed_lm_head_, h); }
  // Every linear of the decoder and the head packed (on), their weights as
  // `type`, or not (off).
  void set_packed(bool on, torch::ScalarType type = torch::kFloat32) {
    model->decoder->set_packed(on, type);
    packed_lm_head_ = on ? pack_linear(lm_head, type) : nullptr;
    packed_ = on;
    packed_type_ = type;
  }
  bool packed() const { return packed_; }
  torch::ScalarType packed_type() const { return packed_type_; }

 private:
  std::shared_ptr<const PackedLinear> packed_lm_head_;
  bool packed_ = false;
  torch::ScalarType packed_type_ = torch::kFloat32;
};
TORCH_MODULE(OptCausalLM);

// While it lives, the decoder's linears run on packed copies of the
// weights (as `type`), taken here and dropped on the way out, so the weights
// may change after it but not during it. Inside a scope already open with
// the same type (a loaded model's, model/mesh_generation.cpp) another one
// changes nothing: packed once per load; with another type it packs them
// as its own and, on the way out, as they were.
class PackedWeightsScope {
 public:
  PackedWeightsScope(OptCausalLMImpl& model, bool enabled, torch::ScalarType type = torch::kFloat32)
      : model_(enabled && !(model.packed() && model.packed_type() == type) ? &model : nullptr),
        was_packed_(model.packed()),
        previous_type_(model.packed_type()) {
    if (model_) model_->set_packed(true, type);
  }
  ~PackedWeightsScope() {
    if (model_) model_->set_packed(was_packed_, previous_type_);
  }
  PackedWeightsScope(const PackedWeightsScope&) = delete;
  PackedWeightsScope& operator=(const PackedWeightsScope&) = delete;

 private:
  OptCausalLMImpl* model_;
  bool was_packed_;
  torch::ScalarType previous_type_;
};

}  // namespace meshlm
