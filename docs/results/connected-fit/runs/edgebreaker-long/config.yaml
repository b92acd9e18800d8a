# resolved from configs/train/connected-edgebreaker-long.yaml
model:
  tokenizer: edgebreaker
  bins: 128
  bpt_block: 16
  bpt_refs: 32
  bpt_centre: ring_most_faces
  edgebreaker_reach: 32
  max_faces: 400
  max_seq_ratio: 0.69999999999999996
  face_count_condition: true
  face_count_drop_prob: 0.10000000000000001
  face_count_noise: 0.10000000000000001
  decoder:
    layers: 4
    hidden: 256
    heads: 4
    ffn: 1024
    pre_layer_norm: true
    dropout: 0
    attention_dropout: 0
    attention: fused
  encoder:
    width: 128
    heads: 4
    num_latents: 32
    encoder_layers: 2
    decoder_layers: 2
    embed_dim: 16
    num_freqs: 8
    include_pi: false
    qkv_bias: false
    point_queries: true
    trainable: false
    occupancy_decoder: false
    init: generalization-data/encoder
train:
  train_data: generalization-data/meshes/train.h5
  eval_data: generalization-data/meshes/eval.h5
  steps: 24000
  max_tokens: 0
  batch_size: 4
  pack: true
  tokens_per_batch: 0
  grad_accum: 1
  points: 1024
  lr: 0.001
  warmup_start_lr: 9.9999999999999995e-07
  min_lr: 0.0001
  warmup_steps: 200
  weight_decay: 0.10000000000000001
  betas: [0.90000000000000002, 0.98999999999999999]
  grad_clip: 1
  ema_decay: 0
  eval_every: 2000
  eval_batches: 8
  log_every: 50
  checkpoint_every: 500
  keep_last: 2
  seed: 0
  threads: 1
  precision: auto  # bfloat16 on AMD EPYC (avx2 fma avx512f avx512_bf16)
  objective: mesh
  init: sweeps-out/connected-cpu/runs/edgebreaker-unseen/checkpoints/step_19230
  occupancy:
    near_weight: 0.10000000000000001
    kl_weight: 0.001
    queries: 0
    sample_posterior: false
  probe:
    data: generalization-data/meshes/eval.h5
    shapes: 16
    every: 2000
    samples: 2048
    greedy: false
    seen_data: generalization-data/meshes/train.h5
loader:
  shuffle: true
  resample_points: false
  max_seq_ratio: 0.69999999999999996
  prefetch: 4
  augment:
    enabled: true
    scale_min: 0.75
    scale_max: 1.25
    rotate: true
    shift_scale: 0.10000000000000001
distributed:
  timeout_s: 300
