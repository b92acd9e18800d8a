# The demo: the tiny model memorizes a dozen real meshes (no augmentation, a
# high learning rate), so that generations from their own point clouds
# reproduce them. About six minutes on 2 cores. Measured on the demo's 12
# training meshes (40..200 faces): at 300 steps two of them came out as
# another training mesh (condition accuracy 0.83); at 420 all twelve matched
# their targets (CD 1.01x the sampling floor).
defaults: [tiny.yaml]
train:
  train_data: demo-out/prepared/train.h5
  eval_data: demo-out/prepared/eval.h5
  steps: 420
  batch_size: 4
  lr: 1.0e-3
  min_lr: 1.0e-4
  warmup_steps: 20
  eval_every: 100
  eval_batches: 1
  log_every: 10
  checkpoint_every: 100
loader:
  augment: {enabled: false}
