# Issue 41, eleventh try: neighbours at a small share, from the ninth try.
# The ninth try (reference-copy-gaps-cpu.yaml: every reference the target
# with a tenth of its faces dropped) reads and edits its reference, but
# its edits on a neighbour land where the copy lost its place (9.12 on the
# unseen shapes, retrieval 7.18); the eighth (half neighbours at the full
# learning rate, from the copier) unlearned the copy. Here a fifth of the
# steps take one of the retrieval's neighbours as reference and the rest
# the ninth try's gapped copies, at a fifth of the learning rate, so that
# the neighbours can teach what to change without washing the copy out.
# Starts from the ninth try's final weights, 4000 steps.
#   build/meshlm sweep --config configs/sweeps/reference-gaps-neighbours-cpu.yaml
sweep:
  base: ../train/generalization-cpu.yaml
  out: sweeps-out/reference-gaps-neighbours-cpu
  train: [model.tokenizer=edgebreaker, model.encoder.init=generalization-data/encoder, model.encoder.trainable=false,
          train.init=sweeps-out/reference-copy-gaps-cpu/runs/gaps-unseen, train.probe.greedy=false, train.probe.every=2000,
          model.reference=nearest, model.reference_aligned=true, model.reference_lead=1, loader.reference_corrupt_share=0.8,
          train.steps=4000, train.lr=2.0e-4, train.min_lr=2.0e-5, train.warmup_steps=100,
          loader.reference_corruption.max_degrees=0, loader.reference_corruption.max_shift=0,
          loader.reference_corruption.jitter=0.0015, loader.reference_corruption.drop_faces=0.1]
  eval: {limit: 64, samples: 10000, seed: 0, greedy: false, retrieval: train}
  variants:
    - {name: neighbours-unseen}
    - {name: neighbours-unseen-random, eval: {reference: random}}
    - {name: neighbours-seen-self, eval: {data: generalization-data/meshes/train.h5, limit: 32, reference: self}}
