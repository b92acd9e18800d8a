# Issue 41, seventh try (started 2026-12-24, resumes): the sixth try
# (reference-copy-only-cpu.yaml: aligned positions, lead 1, every training
# reference the target) four times as long, 24000 steps on both cores, to
# see whether the copy it began to form (held-out perplexity 87.66 with the
# retrieval's pick, 58.95 with the shape itself, after 6000 steps) becomes
# a copy. Rerun the same command to continue it.
#   build/meshlm sweep --config configs/sweeps/reference-copy-long-cpu.yaml
# It did by step 7800 (training loss 3.5 at step 5000, 0.005 at 7800), so
# it was stopped at step 8092 and that checkpoint evaluated as the variants
# below would be, by hand (`meshlm eval --checkpoint
# sweeps-out/reference-copy-long-cpu/copier-step-8092 ...`, the variants'
# settings; docs/results/reference.md), and the eighth try started from it.
sweep:
  base: ../train/generalization-cpu.yaml
  out: sweeps-out/reference-copy-long-cpu
  train: [model.tokenizer=edgebreaker, model.encoder.init=generalization-data/encoder, model.encoder.trainable=false,
          train.init=sweeps-out/reference-cpu/runs/plain-unseen, train.probe.greedy=false, train.probe.every=6000,
          model.reference=nearest, model.reference_aligned=true, model.reference_lead=1, loader.reference_corrupt_share=1,
          train.steps=24000, loader.reference_corruption.max_degrees=0, loader.reference_corruption.max_shift=0,
          loader.reference_corruption.jitter=0, loader.reference_corruption.drop_faces=0]
  eval: {limit: 64, samples: 10000, seed: 0, greedy: false, retrieval: train}
  variants:
    - {name: copy-long-unseen}
    - {name: copy-long-unseen-random, eval: {reference: random}}
    - {name: copy-long-seen-self, eval: {data: generalization-data/meshes/train.h5, limit: 32, reference: self}}
