# Base run of the paper-scale tokenization ablation: OPT-125M on meshes of at
# most 400 faces (MeshAnything V2, Table 1). Needs far more compute than a
# laptop: see configs/sweeps/tokenization-cpu.yaml for the CPU-sized one.
defaults: [../model/opt-125m.yaml]
model:
  max_faces: 400
train:
  train_data: sweep-data/tokenization/train.h5
  eval_data: sweep-data/tokenization/eval.h5
  steps: 100000
  batch_size: 8
  grad_accum: 1
  points: 4096
  lr: 1.0e-4
  warmup_steps: 1000
  eval_every: 2000
  eval_batches: 64
  checkpoint_every: 2000
  keep_last: 3
  precision: auto  # bfloat16 where the CPU has bfloat16 units (AMX, AVX512_BF16), float32 elsewhere
