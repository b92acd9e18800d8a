# Base run of the CPU-scale tokenization study (configs/sweeps/
# tokenization-cpu.yaml and tokenization-cpu-steps.yaml). At this scale a
# model learns geometry by memorizing: the tiny model without augmentation on
# the small real meshes of the training split (41 from the dev corpus), long
# enough that AMT reproduces them from their own point clouds (2000 steps of
# batch 4: about 195 epochs, 0.42 s/step here). Data: `make sweep-cpu-data
# CORPUS=DIR` prepares sweep-data/tokenization-cpu/ (meshes of 40..100
# faces, 32 held out).
defaults: [tiny.yaml]
train:
  train_data: sweep-data/tokenization-cpu/train.h5
  eval_data: sweep-data/tokenization-cpu/eval.h5
  steps: 2000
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
