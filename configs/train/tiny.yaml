# The tiny model on the demo's prepared data: about five minutes on 2 cores.
defaults: [../model/tiny.yaml]
train:
  train_data: demo-out/prepared/train.h5
  eval_data: demo-out/prepared/eval.h5
  steps: 150
  batch_size: 2
  grad_accum: 1
  points: 1024
  lr: 1.0e-3
  warmup_start_lr: 1.0e-6
  min_lr: 1.0e-4
  warmup_steps: 15
  weight_decay: 0.1
  betas: [0.9, 0.99]
  grad_clip: 1.0
  eval_every: 50
  eval_batches: 4
  log_every: 10
  checkpoint_every: 50
  keep_last: 2
  seed: 0
  threads: 0
loader:
  max_seq_ratio: 0.70
  prefetch: 4
  augment: {enabled: true, scale_min: 0.75, scale_max: 1.25, rotate: true, shift_scale: 0.1}
