# A few million parameters: tests, the demo, CPU sweeps (meshes up to 400
# faces, as the paper's tokenization ablation).
model:
  tokenizer: amt
  bins: 128
  max_faces: 400
  decoder: {layers: 4, hidden: 256, heads: 4, ffn: 1024, pre_layer_norm: true, dropout: 0.0}
  encoder: {width: 128, heads: 4, num_latents: 32, encoder_layers: 2, decoder_layers: 2, embed_dim: 16, trainable: true}
