// The OPT decoder as MeshAnything V2 uses it, with its parameter names:
// token + role ("token_embed_positions") + segment ("cond_embed") + learned
// position embeddings (OPT's offset of 2), ReLU blocks, pre- or post-LN.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "model/model_config.hpp"

namespace meshlm {

// Keys and values of one layer for the positions seen so far, in storage
// that grows by doubling: a step writes its position in place instead of
// concatenating (which copied the whole cache at every token).
class LayerCache {
 public:
  // Appends k and v (B, H, T, D); returns views (B, H, length, D) of every
  // position so far.
  std::pair<torch::Tensor, torch::Tensor> append(const torch::Tensor& k, const torch::Tensor& v);
  // Keeps only the batch rows `rows` (int64 indices), in that order.
  void keep_rows(const torch::Tensor& rows);
  int64_t length() const { return length_; }

 private:
  torch::Tensor keys_, values_;  // (B, H, capacity, D)
  int64_t length_ = 0;
};

// Every layer's cache; all rows of a batch share one length (generation
// starts them together and drops finished ones).
struct KVCache {
  std::vector<LayerCache> layers;
  int64_t length() const { return layers.empty() ? 0 : layers[0].length(); }
  void keep_rows(const torch::Tensor& rows) {
    for (LayerCache& l : layers) l.keep_rows(rows);
  }
};

class OptAttentionImpl : public torch::nn::Module {
 public:
  OptAttentionImpl(int hidden, int heads, double dropout, bool fused);
  // x: (B, T, hidden). With a cache, appends this step's keys and values.
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& key_mask, LayerCache* cache,
                        const torch::Tensor& sample_ids = {});

 private:
  int heads_;
  double dropout_;
  bool fused_;
  torch::nn::Linear q_proj{nullptr}, k_proj{nullptr}, v_proj{nullptr}, out_proj{nullptr};
};
TORCH_MODULE(OptAttention);

class OptLayerImpl : public torch::nn::Module {
 public:
  OptLayerImpl(const DecoderConfig& c);
  torch::Tensor forward(torch::Tensor x, const torch::Tensor& key_mask, LayerCache* cache,
                        const torch::Tensor& sample_ids = {});

 private:
  bool pre_ln_;
  double dropout_;
  OptAttention self_attn{nullptr};
  torch::nn::LayerNorm self_attn_layer_norm{nullptr}, final_layer_norm{nullptr};
  torch::nn::Linear fc1{nullptr}, fc2{nullptr};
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

  int hidden() const { return hidden_; }

 private:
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
};
TORCH_MODULE(OptCausalLM);

}  // namespace meshlm
