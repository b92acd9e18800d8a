#include "model/point_encoder.hpp"

#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "model/packed_linear.hpp"

namespace meshlm {

namespace nn = torch::nn;

namespace {

// softmax((q s)(k s)^T) v with s = head_dim^-1/4, Michelangelo's scaling.
// ATen's matmul: the products that cost are the layers' (rows_linear), and
// the fused kernel measured no faster on opt-125m's encoder.
torch::Tensor perceiver_attention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v) {
  const double s = 1.0 / std::sqrt(std::sqrt(static_cast<double>(q.size(-1))));
  torch::Tensor w = torch::softmax(torch::matmul(q * s, (k * s).transpose(-2, -1)), -1);
  return torch::matmul(w, v);
}

}  // namespace

PerceiverSelfAttentionImpl::PerceiverSelfAttentionImpl(int width, int heads, bool qkv_bias) : heads_(heads) {
  c_qkv = register_module("c_qkv", nn::Linear(nn::LinearOptions(width, 3 * width).bias(qkv_bias)));
  c_proj = register_module("c_proj", nn::Linear(width, width));
}

torch::Tensor PerceiverSelfAttentionImpl::forward(const torch::Tensor& x) {
  const int64_t b = x.size(0), t = x.size(1), width = x.size(2), d = width / heads_;
  // (B, T, H, 3D) split into q, k, v of (B, T, H, D), then heads first.
  std::vector<torch::Tensor> qkv = rows_linear(c_qkv, x, packed_qkv_).view({b, t, heads_, 3 * d}).split(d, -1);
  torch::Tensor out = perceiver_attention(qkv[0].transpose(1, 2), qkv[1].transpose(1, 2), qkv[2].transpose(1, 2));
  return rows_linear(c_proj, out.transpose(1, 2).reshape({b, t, width}), packed_proj_);
}

void PerceiverSelfAttentionImpl::set_packed(bool on, torch::ScalarType type) {
  packed_qkv_ = pack_linear_if(on, c_qkv, type);
  packed_proj_ = pack_linear_if(on, c_proj, type);
}

PerceiverCrossAttentionImpl::PerceiverCrossAttentionImpl(int width, int heads, bool qkv_bias) : heads_(heads) {
  c_q = register_module("c_q", nn::Linear(nn::LinearOptions(width, width).bias(qkv_bias)));
  c_kv = register_module("c_kv", nn::Linear(nn::LinearOptions(width, 2 * width).bias(qkv_bias)));
  c_proj = register_module("c_proj", nn::Linear(width, width));
}

torch::Tensor PerceiverCrossAttentionImpl::forward(const torch::Tensor& x, const torch::Tensor& data) {
  const int64_t b = x.size(0), t = x.size(1), width = x.size(2), d = width / heads_, n = data.size(1);
  torch::Tensor q = rows_linear(c_q, x, packed_q_).view({b, t, heads_, d}).transpose(1, 2);
  std::vector<torch::Tensor> kv = rows_linear(c_kv, data, packed_kv_).view({b, n, heads_, 2 * d}).split(d, -1);
  torch::Tensor out = perceiver_attention(q, kv[0].transpose(1, 2), kv[1].transpose(1, 2));
  return rows_linear(c_proj, out.transpose(1, 2).reshape({b, t, width}), packed_proj_);
}

void PerceiverCrossAttentionImpl::set_packed(bool on, torch::ScalarType type) {
  packed_q_ = pack_linear_if(on, c_q, type);
  packed_kv_ = pack_linear_if(on, c_kv, type);
  packed_proj_ = pack_linear_if(on, c_proj, type);
}

PerceiverMlpImpl::PerceiverMlpImpl(int width) {
  c_fc = register_module("c_fc", nn::Linear(width, 4 * width));
  c_proj = register_module("c_proj", nn::Linear(4 * width, width));
}

torch::Tensor PerceiverMlpImpl::forward(const torch::Tensor& x) {
  return rows_linear(c_proj, torch::gelu(rows_linear(c_fc, x, packed_fc_)), packed_proj_);
}

void PerceiverMlpImpl::set_packed(bool on, torch::ScalarType type) {
  packed_fc_ = pack_linear_if(on, c_fc, type);
  packed_proj_ = pack_linear_if(on, c_proj, type);
}

ResidualAttentionBlockImpl::ResidualAttentionBlockImpl(int width, int heads, bool qkv_bias) {
  attn = register_module("attn", PerceiverSelfAttention(width, heads, qkv_bias));
  ln_1 = register_module("ln_1", nn::LayerNorm(nn::LayerNormOptions({width})));
  mlp = register_module("mlp", PerceiverMlp(width));
  ln_2 = register_module("ln_2", nn::LayerNorm(nn::LayerNormOptions({width})));
}

torch::Tensor ResidualAttentionBlockImpl::forward(torch::Tensor x) {
  x = x + attn(ln_1(x));
  return x + mlp(ln_2(x));
}

void ResidualAttentionBlockImpl::set_packed(bool on, torch::ScalarType type) {
  attn->set_packed(on, type);
  mlp->set_packed(on, type);
}

ResidualCrossAttentionBlockImpl::ResidualCrossAttentionBlockImpl(int width, int heads, bool qkv_bias) {
  attn = register_module("attn", PerceiverCrossAttention(width, heads, qkv_bias));
  ln_1 = register_module("ln_1", nn::LayerNorm(nn::LayerNormOptions({width})));
  ln_2 = register_module("ln_2", nn::LayerNorm(nn::LayerNormOptions({width})));
  mlp = register_module("mlp", PerceiverMlp(width));
  ln_3 = register_module("ln_3", nn::LayerNorm(nn::LayerNormOptions({width})));
}

torch::Tensor ResidualCrossAttentionBlockImpl::forward(torch::Tensor x, const torch::Tensor& data) {
  x = x + attn(ln_1(x), ln_2(data));
  return x + mlp(ln_3(x));
}

void ResidualCrossAttentionBlockImpl::set_packed(bool on, torch::ScalarType type) {
  attn->set_packed(on, type);
  mlp->set_packed(on, type);
}

PerceiverTransformerImpl::PerceiverTransformerImpl(int width, int heads, int layers, bool qkv_bias) {
  resblocks = register_module("resblocks", nn::ModuleList());
  for (int i = 0; i < layers; ++i) resblocks->push_back(ResidualAttentionBlock(width, heads, qkv_bias));
}

torch::Tensor PerceiverTransformerImpl::forward(torch::Tensor x) {
  for (const auto& block : *resblocks) x = block->as<ResidualAttentionBlock>()->forward(x);
  return x;
}

void PerceiverTransformerImpl::set_packed(bool on, torch::ScalarType type) {
  for (const auto& block : *resblocks) block->as<ResidualAttentionBlock>()->set_packed(on, type);
}

CrossAttentionEncoderImpl::CrossAttentionEncoderImpl(const EncoderConfig& c)
    : num_freqs_(c.num_freqs), include_pi_(c.include_pi), point_queries_(c.point_queries) {
  query = register_parameter("query", torch::randn({c.num_latents + 1, c.width}) * 0.02);
  const int fourier_dim = 3 * (2 * c.num_freqs + 1);
  input_proj = register_module("input_proj", nn::Linear(fourier_dim + 3, c.width));
  cross_attn = register_module("cross_attn", ResidualCrossAttentionBlock(c.width, c.heads, c.qkv_bias));
  self_attn = register_module("self_attn", PerceiverTransformer(c.width, c.heads, c.encoder_layers, c.qkv_bias));
  ln_post = register_module("ln_post", nn::LayerNorm(nn::LayerNormOptions({c.width})));
}

torch::Tensor fourier_features(const torch::Tensor& xyz, int num_freqs, bool include_pi) {
  torch::Tensor freqs = torch::pow(2.0, torch::arange(num_freqs, xyz.options()));
  if (include_pi) freqs = freqs * M_PI;
  const torch::Tensor scaled = (xyz.unsqueeze(-1) * freqs).flatten(-2);
  return torch::cat({xyz, scaled.sin(), scaled.cos()}, -1);
}

torch::Tensor farthest_point_indices(const torch::Tensor& xyz, int64_t k) {
  torch::NoGradGuard no_grad;
  const int64_t b = xyz.size(0), p = xyz.size(1);
  const torch::Tensor x = xyz.to(torch::kFloat64);  // ties broken the same in every dtype
  torch::Tensor picked = torch::empty({b, k}, torch::kLong);
  torch::Tensor nearest = torch::full({b, p}, std::numeric_limits<double>::infinity(), x.options());
  torch::Tensor next = torch::zeros({b}, torch::kLong);
  for (int64_t i = 0; i < k; ++i) {
    picked.select(1, i).copy_(next);
    const torch::Tensor centre = x.gather(1, next.view({b, 1, 1}).expand({b, 1, 3}));
    nearest = torch::minimum(nearest, (x - centre).pow(2).sum(-1));
    next = nearest.argmax(1);
  }
  return picked;
}

torch::Tensor CrossAttentionEncoderImpl::forward(const torch::Tensor& points) {
  using torch::indexing::Slice;
  const torch::Tensor xyz = points.index({"...", Slice(0, 3)});
  const torch::Tensor normals = points.index({"...", Slice(3, 6)});
  const torch::Tensor data =
      rows_linear(input_proj, torch::cat({fourier_features(xyz, num_freqs_, include_pi_), normals}, -1), packed_input_proj_);
  torch::Tensor latents = query.unsqueeze(0).expand({points.size(0), query.size(0), query.size(1)});
  if (point_queries_) {
    const int64_t k = query.size(0) - 1;  // the shape-embedding query stays learned
    MESHLM_CHECK(points.size(1) >= k, "model.encoder.point_queries needs at least num_latents (" << k << ") points, got "
                                                                                                   << points.size(1));
    const torch::Tensor picked = farthest_point_indices(xyz, k);
    const torch::Tensor anchors = data.gather(1, picked.unsqueeze(-1).expand({-1, -1, data.size(2)}));
    latents = torch::cat({latents.narrow(1, 0, 1), latents.narrow(1, 1, k) + anchors}, 1);
  }
  latents = self_attn(cross_attn(latents, data));
  return ln_post(latents);
}

void CrossAttentionEncoderImpl::set_packed(bool on, torch::ScalarType type) {
  packed_input_proj_ = pack_linear_if(on, input_proj, type);
  cross_attn->set_packed(on, type);
  self_attn->set_packed(on, type);
}

CrossAttentionDecoderImpl::CrossAttentionDecoderImpl(const EncoderConfig& c)
    : num_freqs_(c.num_freqs), include_pi_(c.include_pi) {
  const int fourier_dim = 3 * (2 * c.num_freqs + 1);
  query_proj = register_module("query_proj", nn::Linear(fourier_dim, c.width));
  cross_attn_decoder = register_module("cross_attn_decoder", ResidualCrossAttentionBlock(c.width, c.heads, c.qkv_bias));
  ln_post = register_module("ln_post", nn::LayerNorm(nn::LayerNormOptions({c.width})));
  output_proj = register_module("output_proj", nn::Linear(c.width, 1));
}

torch::Tensor CrossAttentionDecoderImpl::forward(const torch::Tensor& queries, const torch::Tensor& latents) {
  const torch::Tensor x = cross_attn_decoder(query_proj(fourier_features(queries, num_freqs_, include_pi_)), latents);
  return output_proj(ln_post(x)).squeeze(-1);
}

torch::Tensor ShapePosterior::sample(torch::Generator gen) const {
  return mean + torch::exp(0.5 * logvar) * torch::randn(mean.sizes(), gen, mean.options());
}

// Averaged over a shape's latent elements, as Michelangelo's
// DiagonalGaussianDistribution.kl (a mean, not the usual sum): its kl_weight
// of 1e-3 is meant for that scale. Summed over 32 x 16 elements, the same
// weight pressed the posterior onto the prior 512 times harder, and
// pretraining did not learn (docs/results/pretraining.md).
torch::Tensor ShapePosterior::kl() const {
  return 0.5 * (mean.pow(2) + logvar.exp() - 1.0 - logvar).mean({1, 2});
}

ShapePerceiverImpl::ShapePerceiverImpl(const EncoderConfig& c) : embed_dim_(c.embed_dim) {
  encoder = register_module("encoder", CrossAttentionEncoder(c));
  pre_kl = register_module("pre_kl", nn::Linear(c.width, 2 * c.embed_dim));
  // meshlm's start, not Michelangelo's: a fresh encoder's posterior starts
  // narrow (log-variance bias -4, std 0.14). Starting at std 1 the sampled
  // latents are mostly noise, and a geometry decoder trained on them reads
  // the posterior mean (what the mesh decoder is fed) as another input: at
  // 300 steps on ellipsoids, IoU 0.63 from samples but 0.08 from the mean.
  // Loaded weights replace it; mesh training never reads the variance half.
  {
    torch::NoGradGuard no_grad;
    pre_kl->bias.index({torch::indexing::Slice(c.embed_dim, 2 * c.embed_dim)}).fill_(-4.0);
  }
  post_kl = register_module("post_kl", nn::Linear(c.embed_dim, c.width));
  transformer = register_module("transformer", PerceiverTransformer(c.width, c.heads, c.decoder_layers, c.qkv_bias));
  if (c.occupancy_decoder) geo_decoder = register_module("geo_decoder", CrossAttentionDecoder(c));
}

torch::Tensor ShapePerceiverImpl::encode_latents(const torch::Tensor& points) { return encoder(points); }

void ShapePerceiverImpl::set_packed(bool on, torch::ScalarType type) {
  encoder->set_packed(on, type);
  transformer->set_packed(on, type);
  packed_ = on;
  packed_type_ = type;
}

ShapePosterior ShapePerceiverImpl::posterior(const torch::Tensor& latents) {
  using torch::indexing::Slice;
  const torch::Tensor moments = pre_kl(latents);
  return {moments.index({"...", Slice(0, embed_dim_)}),
          moments.index({"...", Slice(embed_dim_, 2 * embed_dim_)}).clamp(-30.0, 20.0)};
}

torch::Tensor ShapePerceiverImpl::decode(const torch::Tensor& z) { return transformer(post_kl(z)); }

torch::Tensor ShapePerceiverImpl::to_shape_latents(const torch::Tensor& latents) {
  using torch::indexing::Slice;
  const torch::Tensor mean = pre_kl(latents).index({"...", Slice(0, embed_dim_)});
  return decode(mean);
}

torch::Tensor ShapePerceiverImpl::query_occupancy(const torch::Tensor& queries, const torch::Tensor& decoded) {
  MESHLM_CHECK(has_occupancy_decoder(), "this model has no occupancy decoder (model.encoder.occupancy_decoder: false)");
  return geo_decoder(queries, decoded);
}

}  // namespace meshlm
