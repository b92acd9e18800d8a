// MeshLM: point-cloud prefix + (optional face-count token) + OPT decoder +
// LM head, the MeshAnything V2 model. Token ids here are the model
// vocabulary: raw tokenizer tokens + 3, with 0 bos, 1 eos, 2 pad.
#pragma once

#include <torch/torch.h>

#include <memory>

#include "data/tokenizers/tokenizer.hpp"
#include "model/model_config.hpp"
#include "model/opt_decoder.hpp"
#include "model/point_encoder.hpp"

namespace meshlm {

inline constexpr int kBos = 0, kEos = 1, kPad = 2, kTokenShift = 3;

// A batch of mesh sequences laid out as the reference trains on them.
struct TokenBatch {
  torch::Tensor tokens;  // (B, L) int64: bos, tokens + 3, eos, then pad
  torch::Tensor roles;   // (B, L) int64: 0 bos, tokenizer roles, 1 eos, 2 pad
  torch::Tensor mask;    // (B, L) bool: true up to and including eos
};

// Lays out encoded sequences (raw tokens and roles) with bos, eos and padding.
TokenBatch make_token_batch(const std::vector<Encoded>& sequences);

// The same sequences end to end, without padding: each one's bos, tokens + 3
// and eos, one after another. forward_packed puts each sample's prefix
// before its tokens in one row.
struct PackedTokens {
  torch::Tensor tokens;          // (N) int64
  torch::Tensor roles;           // (N) int64
  std::vector<int64_t> lengths;  // per sample, bos and eos included; they sum to N
};
PackedTokens make_packed_tokens(const std::vector<Encoded>& sequences);

struct LossOutput {
  torch::Tensor loss;     // mean cross entropy over predicted positions
  torch::Tensor logits;   // (B, L, vocab): logits[:, j] predicts tokens[:, j]
  int64_t tokens = 0;     // positions counted in the loss
};

class MeshLMImpl : public torch::nn::Module {
 public:
  explicit MeshLMImpl(const ModelConfig& config);

  const ModelConfig& config() const { return config_; }
  int vocab_size() const { return vocab_size_; }
  int num_roles() const { return num_roles_; }

  // (B, P, 6) points with normals -> (B, prefix_length, hidden). `face_ids`:
  // (B) int64 indices into the face-count book (max_faces = no condition),
  // used only with face_count_condition.
  torch::Tensor encode_prefix(const torch::Tensor& points, const torch::Tensor& face_ids = {});

  // Teacher-forced logits for a batch: bos is predicted from the last prefix
  // position, each later token from the one before it. Not for a model with
  // model.reference (its prefixes differ in length): forward_packed.
  LossOutput forward(const torch::Tensor& points, const TokenBatch& batch, const torch::Tensor& face_ids = {});
  // The same loss with the samples packed into one row (prefix, bos, tokens,
  // eos per sample; attention and positions restart at each): no product is
  // spent on padding. Equal to forward() on the padded batch up to rounding.
  // logits: (1, N, vocab), the predictions of packed.tokens in order.
  // With model.reference, `references` holds one per sample, placed after
  // its prefix (reference_prefix); the loss covers packed.tokens only.
  LossOutput forward_packed(const torch::Tensor& points, const PackedTokens& packed, const torch::Tensor& face_ids = {},
                            const std::vector<Encoded>& references = {});

  // model.reference: one sample's prefix (1, P, hidden) followed by its
  // reference's bos, tokens + 3 and eos, embedded with their roles and the
  // reference segment. Throws when the reference holds more tokens than the
  // model's reference positions (it is refused whole, never cut mid-face).
  torch::Tensor reference_prefix(const torch::Tensor& prefix, const Encoded& reference);

  // Runs the prefix through the decoder, filling `cache`; returns the logits
  // of the last prefix position (B, vocab).
  torch::Tensor start(const torch::Tensor& prefix, KVCache* cache);
  // The same cache, without the logits (generation feeds bos next and reads
  // the logits after it): OptDecoder::prefill.
  void prefill(const torch::Tensor& prefix, KVCache* cache);
  // One step: tokens and roles (B) at the next position; returns (B, vocab).
  torch::Tensor step(const torch::Tensor& tokens, const torch::Tensor& roles, KVCache* cache);

  // Book index for a face count: noise and dropout in training (config).
  torch::Tensor face_count_ids(const std::vector<int>& counts, bool training, torch::Generator gen = {}) const;

  OptCausalLM transformer{nullptr};
  PointEncoder point_encoder{nullptr};
  torch::nn::Linear cond_head_proj{nullptr}, cond_proj{nullptr};
  torch::nn::Embedding face_count_embed{nullptr};
  // model.reference: added to the reference's positions on top of the
  // prefix segment, which makes their segment one of their own.
  torch::nn::Embedding reference_embed{nullptr};

 private:
  torch::Tensor decoder_logits(torch::Tensor x, const torch::Tensor& segment, const torch::Tensor& positions,
                               const torch::Tensor& key_mask, KVCache* cache);
  LossOutput token_loss(torch::Tensor logits, const torch::Tensor& targets, int64_t tokens) const;
  ModelConfig config_;
  int vocab_size_;
  int num_roles_;
};
TORCH_MODULE(MeshLM);

// Eval mode without a graph for a scope (validation, scoring); the module's
// mode is restored after.
class ScoringScope {
 public:
  explicit ScoringScope(torch::nn::Module& module) : module_(module), was_training_(module.is_training()) { module.eval(); }
  ~ScoringScope() { module_.train(was_training_); }
  ScoringScope(const ScoringScope&) = delete;
  ScoringScope& operator=(const ScoringScope&) = delete;

 private:
  torch::NoGradGuard no_grad_;
  torch::nn::Module& module_;
  bool was_training_;
};

}  // namespace meshlm
