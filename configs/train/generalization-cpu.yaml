# Base run of issue 21's generalization study (configs/sweeps/
# generalization-cpu.yaml): the tiny model on make corpus's meshes of 40..100
# faces, with the loader's reference augmentation (its defaults), 12000 steps
# (sized at 0.8 s/step for the issue's 3 hours; packed, the frozen run took
# 0.46 s/step, 1.5 hours), and a probe of 16
# held-out shapes every 1000 steps (RUN/probe.svg: their CD against training
# hours). Data and the pretrained encoder: `make generalization-data`.
defaults: [tiny.yaml]
model:
  # As the pretrained encoder (configs/train/pretrain-occupancy.yaml), so that
  # frozen, fine-tuned and scratch differ only in their start.
  encoder: {point_queries: true}
  # As the paper's V2 model: the study's best variant then gives Table 3 by
  # evaluation alone (eval.faces_scale), without another training.
  face_count_condition: true
train:
  train_data: generalization-data/meshes/train.h5
  eval_data: generalization-data/meshes/eval.h5
  steps: 12000
  batch_size: 4
  # Packed rows: the loss and gradients of the padded batch, 1.25x the useful
  # tokens per second on this data (bench/bench_packing on this config).
  pack: true
  lr: 1.0e-3  # the CPU tokenization study's, which learns its 41 meshes in 2000 steps
  min_lr: 1.0e-4
  warmup_steps: 200
  eval_every: 1000
  eval_batches: 8
  checkpoint_every: 500
  keep_last: 2
  log_every: 50
  probe: {data: generalization-data/meshes/eval.h5, shapes: 16, every: 1000}
