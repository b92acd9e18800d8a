# MeshAnything V2's released model: facebook/opt-350m sizes, post-LayerNorm
# (do_layer_norm_before = false), word_embed_proj_dim = hidden.
model:
  tokenizer: amt
  bins: 128
  max_faces: 1600
  decoder: {layers: 24, hidden: 1024, heads: 16, ffn: 4096, pre_layer_norm: false, dropout: 0.1}
  encoder: {width: 768, heads: 12, num_latents: 256, encoder_layers: 8, decoder_layers: 16, embed_dim: 64}
