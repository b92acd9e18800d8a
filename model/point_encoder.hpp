// Michelangelo's shape encoder (AlignedShapeLatentPerceiver, shapevae-256) as
// MeshAnything V2 uses it, with the official parameter names under
// point_encoder.model.shape_model.*: encode_latents and to_shape_latents,
// which MeshAnything runs, and with model.encoder.occupancy_decoder the
// geometry decoder (geo_decoder.*) it is pretrained with.
#pragma once

#include <torch/torch.h>

#include <memory>

#include "model/model_config.hpp"
#include "model/packed_linear.hpp"

namespace meshlm {

// Self-attention with the interleaved per-head qkv layout of c_qkv:
// Linear(width, 3 width) viewed as (heads, [q | k | v]); q and k are each
// scaled by head_dim^-1/4.
class PerceiverSelfAttentionImpl : public torch::nn::Module {
 public:
  PerceiverSelfAttentionImpl(int width, int heads, bool qkv_bias);
  torch::Tensor forward(const torch::Tensor& x);
  void set_packed(bool on, torch::ScalarType type);

 private:
  int heads_;
  torch::nn::Linear c_qkv{nullptr}, c_proj{nullptr};
  std::shared_ptr<const PackedLinear> packed_qkv_, packed_proj_;
};
TORCH_MODULE(PerceiverSelfAttention);

class PerceiverCrossAttentionImpl : public torch::nn::Module {
 public:
  PerceiverCrossAttentionImpl(int width, int heads, bool qkv_bias);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& data);
  void set_packed(bool on, torch::ScalarType type);

 private:
  int heads_;
  torch::nn::Linear c_q{nullptr}, c_kv{nullptr}, c_proj{nullptr};
  std::shared_ptr<const PackedLinear> packed_q_, packed_kv_, packed_proj_;
};
TORCH_MODULE(PerceiverCrossAttention);

// c_fc -> exact GELU -> c_proj, width -> 4 width -> width.
class PerceiverMlpImpl : public torch::nn::Module {
 public:
  explicit PerceiverMlpImpl(int width);
  torch::Tensor forward(const torch::Tensor& x);
  void set_packed(bool on, torch::ScalarType type);

 private:
  torch::nn::Linear c_fc{nullptr}, c_proj{nullptr};
  std::shared_ptr<const PackedLinear> packed_fc_, packed_proj_;
};
TORCH_MODULE(PerceiverMlp);

// Pre-LN block: x + attn(ln_1 x); x + mlp(ln_2 x).
class ResidualAttentionBlockImpl : public torch::nn::Module {
 public:
  ResidualAttentionBlockImpl(int width, int heads, bool qkv_bias);
  torch::Tensor forward(torch::Tensor x);
  void set_packed(bool on, torch::ScalarType type);

 private:
  PerceiverSelfAttention attn{nullptr};
  torch::nn::LayerNorm ln_1{nullptr}, ln_2{nullptr};
  PerceiverMlp mlp{nullptr};
};
TORCH_MODULE(ResidualAttentionBlock);

// A stack of blocks named resblocks.N.
class PerceiverTransformerImpl : public torch::nn::Module {
 public:
  PerceiverTransformerImpl(int width, int heads, int layers, bool qkv_bias);
  torch::Tensor forward(torch::Tensor x);
  void set_packed(bool on, torch::ScalarType type);

 private:
  torch::nn::ModuleList resblocks;
};
TORCH_MODULE(PerceiverTransformer);

// x + attn(ln_1 x, ln_2 data); x + mlp(ln_3 x).
class ResidualCrossAttentionBlockImpl : public torch::nn::Module {
 public:
  ResidualCrossAttentionBlockImpl(int width, int heads, bool qkv_bias);
  torch::Tensor forward(torch::Tensor x, const torch::Tensor& data);
  void set_packed(bool on, torch::ScalarType type);

 private:
  PerceiverCrossAttention attn{nullptr};
  torch::nn::LayerNorm ln_1{nullptr}, ln_2{nullptr}, ln_3{nullptr};
  PerceiverMlp mlp{nullptr};
};
TORCH_MODULE(ResidualCrossAttentionBlock);

// Michelangelo's FourierEmbedder with include_input: per coordinate,
// frequencies 2^0..2^(F-1) (times pi when configured), laid out as
// [xyz, sin(all), cos(all)]: (..., 3) -> (..., 3 (2F + 1)).
torch::Tensor fourier_features(const torch::Tensor& xyz, int num_freqs, bool include_pi);

// Indices (B, k) of k farthest-point samples of xyz (B, P, 3), starting at
// point 0: each next one is the point farthest from those taken.
torch::Tensor farthest_point_indices(const torch::Tensor& xyz, int64_t k);

// Queries attend to the embedded point cloud once, then self-attention.
class CrossAttentionEncoderImpl : public torch::nn::Module {
 public:
  explicit CrossAttentionEncoderImpl(const EncoderConfig& c);
  // points: (B, P, 6) xyz + normal -> (B, 1 + num_latents, width)
  torch::Tensor forward(const torch::Tensor& points);
  void set_packed(bool on, torch::ScalarType type);

 private:
  int num_freqs_;
  bool include_pi_;
  bool point_queries_;
  torch::Tensor query;
  torch::nn::Linear input_proj{nullptr};
  std::shared_ptr<const PackedLinear> packed_input_proj_;
  ResidualCrossAttentionBlock cross_attn{nullptr};
  PerceiverTransformer self_attn{nullptr};
  torch::nn::LayerNorm ln_post{nullptr};
};
TORCH_MODULE(CrossAttentionEncoder);

// Occupancy logits of query points from decoded shape latents: the queries'
// Fourier features cross-attend to the latents, then one logit each.
class CrossAttentionDecoderImpl : public torch::nn::Module {
 public:
  explicit CrossAttentionDecoderImpl(const EncoderConfig& c);
  // queries (B, Q, 3), latents (B, num_latents, width) -> (B, Q)
  torch::Tensor forward(const torch::Tensor& queries, const torch::Tensor& latents);

 private:
  int num_freqs_;
  bool include_pi_;
  torch::nn::Linear query_proj{nullptr};
  ResidualCrossAttentionBlock cross_attn_decoder{nullptr};
  torch::nn::LayerNorm ln_post{nullptr};
  torch::nn::Linear output_proj{nullptr};
};
TORCH_MODULE(CrossAttentionDecoder);

// The KL bottleneck's posterior per latent (B, num_latents, embed_dim).
struct ShapePosterior {
  torch::Tensor mean, logvar;  // logvar clamped to [-30, 20] as Michelangelo's
  torch::Tensor sample(torch::Generator gen = {}) const;
  // KL to N(0, I), summed over latents and channels, per shape: (B).
  torch::Tensor kl() const;
};

class ShapePerceiverImpl : public torch::nn::Module {
 public:
  explicit ShapePerceiverImpl(const EncoderConfig& c);
  // (B, P, 6) -> (B, 1 + num_latents, width): shape embedding, then latents.
  torch::Tensor encode_latents(const torch::Tensor& points);
  // (B, num_latents, width) -> the posterior of pre_kl.
  ShapePosterior posterior(const torch::Tensor& latents);
  // (B, num_latents, embed_dim) -> (B, num_latents, width): post_kl and the
  // latent transformer.
  torch::Tensor decode(const torch::Tensor& z);
  // (B, num_latents, width) -> (B, num_latents, width): the posterior's mean
  // (no sampling), decoded.
  torch::Tensor to_shape_latents(const torch::Tensor& latents);
  bool has_occupancy_decoder() const { return !geo_decoder.is_empty(); }
  // queries (B, Q, 3) in the encoder's frame, decoded latents -> logits (B, Q).
  torch::Tensor query_occupancy(const torch::Tensor& queries, const torch::Tensor& decoded);
  // The linears that encode_latents and to_shape_latents run with many rows
  // (the encoder's and the latent transformer's) on snapshots of their
  // weights packed as `type` (PackedLinear), without gradients; off drops
  // them. PackedEncoderScope below holds them for a generator's life.
  void set_packed(bool on, torch::ScalarType type = torch::kFloat32);
  bool packed() const { return packed_; }
  torch::ScalarType packed_type() const { return packed_type_; }

 private:
  int embed_dim_;
  bool packed_ = false;
  torch::ScalarType packed_type_ = torch::kFloat32;
  CrossAttentionEncoder encoder{nullptr};
  torch::nn::Linear pre_kl{nullptr}, post_kl{nullptr};
  PerceiverTransformer transformer{nullptr};
  CrossAttentionDecoder geo_decoder{nullptr};
};
TORCH_MODULE(ShapePerceiver);

// point_encoder.model.shape_model, as the official checkpoint nests it.
struct ShapeModelHolderImpl : torch::nn::Module {
  explicit ShapeModelHolderImpl(const EncoderConfig& c)
      : shape_model(register_module("shape_model", ShapePerceiver(c))) {}
  ShapePerceiver shape_model;
};
TORCH_MODULE(ShapeModelHolder);

struct PointEncoderImpl : torch::nn::Module {
  explicit PointEncoderImpl(const EncoderConfig& c) : model(register_module("model", ShapeModelHolder(c))) {}
  ShapePerceiver& shape() { return model->shape_model; }
  ShapeModelHolder model;
};
TORCH_MODULE(PointEncoder);

// While it lives, the shape encoder's products run on its weights packed as
// `type`, taken here and dropped on the way out (the weights may not change
// in between). MeshGenerator holds one under --bf16 on a CPU with bfloat16
// units: opt-125m's encoder (170M weights) took as long for a cloud as
// batch 16 took to decode it 256 tokens, in float32 at 86% of the FMA peak.
class PackedEncoderScope {
 public:
  PackedEncoderScope(ShapePerceiverImpl& shape, torch::ScalarType type) : shape_(shape) { shape_.set_packed(true, type); }
  ~PackedEncoderScope() { shape_.set_packed(false); }
  PackedEncoderScope(const PackedEncoderScope&) = delete;
  PackedEncoderScope& operator=(const PackedEncoderScope&) = delete;

 private:
  ShapePerceiverImpl& shape_;
};

}  // namespace meshlm
