# Base run of the CPU-scale tokenization study (configs/sweeps/
# tokenization-cpu.yaml and tokenization-cpu-steps.yaml). At this scale a
# model learns geometry by memorizing: the tiny model without augmentation on
# 32 small real meshes, long enough that AMT reproduces them from their own
# point clouds. Data: `make sweep-cpu-data CORPUS=DIR` prepares
# sweep-data/tokenization-cpu/ (meshes of 40..100 faces, 32 held out).
defaults: [tiny.yaml]
train:
  train_data: sweep-data/tokenization-cpu/train.h5
  eval_data: sweep-data/tokenization-cpu/eval.h5
  steps: 1200
  batch_size: 4
  lr: 1.0e-3
  min_lr: 1.0e-4
  warmup_steps: 30
  eval_every: 200
  eval_batches: 8
  checkpoint_every: 100
  log_every: 20
loader:
  augment: {enabled: false}
