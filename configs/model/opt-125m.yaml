# facebook/opt-125m sizes (pre-LayerNorm), the paper's ablation model.
model:
  tokenizer: amt
  bins: 128
  max_faces: 1600
  decoder: {layers: 12, hidden: 768, heads: 12, ffn: 3072, pre_layer_norm: true, dropout: 0.1}
  encoder: {width: 768, heads: 12, num_latents: 256, encoder_layers: 8, decoder_layers: 16, embed_dim: 64}
