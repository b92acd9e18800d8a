# Issue 41, tenth try: larger gaps. The ninth try (reference-copy-gaps-cpu.yaml:
# every reference the target with a tenth of its faces dropped, from the
# copier) reads its reference and edits it (2.73x the copy floor; a random
# reference costs 10.47), but on a neighbour its edits are where it lost
# its place (+1.93 above retrieval). This try starts from it and widens
# the gaps toward what a neighbour differs by: a fifth of the faces
# dropped, and vertices jittered by about half a bin (std-dev 0.004, the
# ninth 0.0015). 6000 steps.
#   build/meshlm sweep --config configs/sweeps/reference-copy-gaps2-cpu.yaml
sweep:
  base: ../train/generalization-cpu.yaml
  out: sweeps-out/reference-copy-gaps2-cpu
  train: [model.tokenizer=edgebreaker, model.encoder.init=generalization-data/encoder, model.encoder.trainable=false,
          train.init=sweeps-out/reference-copy-gaps-cpu/runs/gaps-unseen, train.probe.greedy=false, train.probe.every=3000,
          model.reference=nearest, model.reference_aligned=true, model.reference_lead=1, loader.reference_corrupt_share=1,
          train.steps=6000, loader.reference_corruption.max_degrees=0, loader.reference_corruption.max_shift=0,
          loader.reference_corruption.jitter=0.004, loader.reference_corruption.drop_faces=0.2]
  eval: {limit: 64, samples: 10000, seed: 0, greedy: false, retrieval: train}
  variants:
    - {name: gaps2-unseen}
    - {name: gaps2-unseen-random, eval: {reference: random}}
    - {name: gaps2-seen-self, eval: {data: generalization-data/meshes/train.h5, limit: 32, reference: self}}
