// The sizes and switches of a MeshLM, read from configs/model/*.yaml.
// Defaults are MeshAnything V2's (OPT-350M decoder, shapevae-256 encoder).
#pragma once

#include <string>

#include "core/config_reader.hpp"
#include "data/loader.hpp"
#include "data/tokenizers/tokenizer.hpp"

namespace meshlm {

struct DecoderConfig {
  int layers = 24;
  int hidden = 1024;
  int heads = 16;
  int ffn = 4096;
  bool pre_layer_norm = false;  // OPT-350M: do_layer_norm_before = false
  double dropout = 0.1;
  double attention_dropout = 0.0;
  // "fused" (linear memory, fused_attention.hpp) or "reference" (plain
  // matmul + softmax); the same weights and, within rounding, the same results.
  std::string attention = "fused";
};

// Michelangelo's AlignedShapeLatentPerceiver, as MeshAnything uses it.
struct EncoderConfig {
  int width = 768;
  int heads = 12;
  int num_latents = 256;   // plus one shape-embedding query
  int encoder_layers = 8;  // self-attention blocks after the cross-attention
  int decoder_layers = 16; // to_shape_latents' transformer
  int embed_dim = 64;      // KL bottleneck (pre_kl -> 2 * embed_dim)
  int num_freqs = 8;
  bool include_pi = false;
  bool qkv_bias = false;
  // 3DShape2VecSet's point queries (as CraftsMan's use_downsample): latent i
  // starts from the embedding of the i-th farthest-point sample of the cloud
  // plus query[i], not from query[i] alone, so each latent begins anchored
  // to a part of the shape. No new tensors: the official checkpoint (learned
  // queries) still loads, and a model file records which way it was trained.
  bool point_queries = false;
  bool trainable = false;  // the released training code freezes it
  // Builds geo_decoder, the occupancy head of pretraining (train.objective:
  // occupancy); mesh training does not run it.
  bool occupancy_decoder = false;
  // A model file whose encoder weights a mesh-training run starts from (a
  // pretraining run's checkpoint, or official weights converted with
  // scripts/convert_shapevae.py); "" starts from random weights.
  std::string init;
};

struct ModelConfig {
  DecoderConfig decoder;
  EncoderConfig encoder;
  std::string tokenizer = "amt";
  // bins, and bpt's and edgebreaker's knobs: TokenizerOptions' defaults (the
  // other tokenizers ignore the knobs). Block, references and reach change
  // the alphabet, so a checkpoint keeps them.
  int bins = TokenizerOptions{}.bins;
  int bpt_block = TokenizerOptions{}.bpt_block;
  int bpt_refs = TokenizerOptions{}.bpt_refs;
  std::string bpt_centre = bpt_centre_name(TokenizerOptions{}.bpt_centre);  // most_faces | ring_most_faces | lowest
  int edgebreaker_reach = TokenizerOptions{}.edgebreaker_reach;
  int max_faces = 1600;
  double max_seq_ratio = 0.70;
  // Face-count condition (paper, not in the public code): one embedded token
  // after the point prefix; entry max_faces is "no condition".
  bool face_count_condition = false;
  double face_count_drop_prob = 0.1;
  double face_count_noise = 0.1;  // relative std-dev of the count's noise in training
  // Retrieve and edit (issue 41): "nearest" puts a reference mesh's tokens
  // (bos, tokens, eos, with their own segment embedding) between the point
  // prefix and the target, which alone is in the loss; in training a nearby
  // other training mesh (meshlm neighbours), in eval and generate the
  // retrieval baseline's pick. "none": today's model.
  std::string reference = "none";
  // With a reference: the target's positions start where the reference's
  // do (right after the point prefix, as in a model without one), so that
  // token k of each shares a position and a copy lines up; false: the
  // target's follow the reference's (the first tries of issue 41).
  bool reference_aligned = false;
  // With reference_aligned: the reference's token k + lead shares the
  // position of the target's token k. 1: the token the target writes next
  // sits at the query's own position (a copy is attention to one's own
  // position id, which every decoder already does); 0: the same token.
  int reference_lead = 0;

  // Every setting of the `model:` mapping, once (core/settings_table.hpp).
  template <typename Config, typename F>
  static void for_each_setting(Config& c, F&& f) {
    f("", "tokenizer", c.tokenizer, "how meshes become tokens (meshlm formats lists them)");
    f("", "bins", c.bins, "coordinate quantization levels per axis");
    f("", "bpt_block", c.bpt_block, "bpt and edgebreaker: cells per axis of a coordinate block");
    f("", "bpt_refs", c.bpt_refs, "bpt: recently written vertices a reference token can name (0: none)");
    f("", "bpt_centre", c.bpt_centre, "bpt: how the next patch centre is chosen");
    f("", "edgebreaker_reach", c.edgebreaker_reach, "edgebreaker: border places an S label can reach either way");
    f("", "max_faces", c.max_faces, "largest mesh the positions are sized for");
    f("", "max_seq_ratio", c.max_seq_ratio, "tokens per 9 faces the positions hold");
    f("", "face_count_condition", c.face_count_condition, "one embedded face-count token after the point prefix");
    f("", "face_count_drop_prob", c.face_count_drop_prob, "training share with the condition replaced by 'none'");
    f("", "face_count_noise", c.face_count_noise, "relative noise of the face count in training");
    f("", "reference", c.reference, "none, or nearest: a training mesh's tokens as a second prefix to edit");
    f("", "reference_aligned", c.reference_aligned, "the target's positions start where the reference's do (false: after them)");
    f("", "reference_lead", c.reference_lead, "reference_aligned: the reference's token k + lead shares the target's token k's position");
    f("decoder", "layers", c.decoder.layers, "OPT decoder blocks");
    f("decoder", "hidden", c.decoder.hidden, "width of the residual stream");
    f("decoder", "heads", c.decoder.heads, "attention heads (divide hidden)");
    f("decoder", "ffn", c.decoder.ffn, "width of the feed-forward layer");
    f("decoder", "pre_layer_norm", c.decoder.pre_layer_norm, "layer norm before each block (OPT-350M: false)");
    f("decoder", "dropout", c.decoder.dropout, "dropout on the residual branches");
    f("decoder", "attention_dropout", c.decoder.attention_dropout, "dropout on the attention weights");
    f("decoder", "attention", c.decoder.attention, "fused (linear memory) or reference (matmul and softmax)");
    f("encoder", "width", c.encoder.width, "point encoder width");
    f("encoder", "heads", c.encoder.heads, "point encoder attention heads (divide width)");
    f("encoder", "num_latents", c.encoder.num_latents, "latent tokens of the prefix (plus a shape embedding)");
    f("encoder", "encoder_layers", c.encoder.encoder_layers, "self-attention blocks after the cross-attention");
    f("encoder", "decoder_layers", c.encoder.decoder_layers, "blocks of the latents' transformer");
    f("encoder", "embed_dim", c.encoder.embed_dim, "width of the KL bottleneck");
    f("encoder", "num_freqs", c.encoder.num_freqs, "Fourier frequencies of the point embedding");
    f("encoder", "include_pi", c.encoder.include_pi, "Fourier frequencies scaled by pi");
    f("encoder", "qkv_bias", c.encoder.qkv_bias, "biases on the attention projections");
    f("encoder", "point_queries", c.encoder.point_queries, "latents start from farthest-point samples of the cloud");
    f("encoder", "trainable", c.encoder.trainable, "the encoder's weights are optimized (false: frozen)");
    f("encoder", "occupancy_decoder", c.encoder.occupancy_decoder, "build the occupancy head of pretraining");
    f("encoder", "init", c.encoder.init, "model file whose encoder weights the run starts from");
  }

  // What every tokenizer of this model is made with.
  TokenizerOptions tokenizer_options() const;
  // What a loader needs to feed this model, the one place it is derived:
  // tokenizer and its options, the prefix each packed sample carries, and
  // the longest token sequence its positions hold (bos and eos included).
  // Training and eval's perplexity add their own batch settings.
  LoaderConfig loader_settings() const;
  int cond_length() const { return encoder.num_latents + 1; }
  int prefix_length() const { return cond_length() + (face_count_condition ? 1 : 0); }
  // Longest mesh-token sequence (bos ... eos) the positions allow.
  int max_mesh_tokens() const { return static_cast<int>(max_faces * 9 * max_seq_ratio) + 3; }
  bool has_reference() const { return reference == "nearest"; }
  // Positions a reference takes at most (bos ... eos): as many as a target.
  int reference_positions() const { return has_reference() ? max_mesh_tokens() : 0; }
  int max_positions() const {
    return max_mesh_tokens() + prefix_length() + (reference_aligned ? reference_lead : reference_positions());
  }
  // The position of a target's bos after a prefix of `prefix` rows (point
  // prefix and reference): the target follows its reference unless aligned.
  int64_t target_start(int64_t prefix) const { return reference_aligned ? prefix_length() + reference_lead : prefix; }

  // Reads the `model:` mapping of a config; unknown keys are left for the
  // caller's finish() so that one file can hold several sections.
  static ModelConfig read(ConfigReader section);
  static ModelConfig from_file(const std::string& path);
  // The `model:` section as YAML text, and back (checkpoints carry it).
  std::string to_yaml() const;
  static ModelConfig from_yaml_text(const std::string& text, const std::string& source);
  // A model file's config written before the tokenizer knobs existed (no
  // bpt_block key) was trained with the bpt of then: no references, the
  // most-faces centre.
  static ModelConfig from_model_file_text(const std::string& text, const std::string& source);
  void validate() const;
};

}  // namespace meshlm
