# Issue 41, fifth try: the fourth try (reference-aligned-cpu.yaml) with
# model.reference_aligned: true. There, half the training references were the
# target itself in its own frame, and the training loss fell exactly as
# with the third try's rotated copies: in 6000 steps the decoder did not
# learn to find, 150 positions back, the token it was about to write. Here
# the target's positions start where the reference's do (right after the
# point prefix, a plain model's positions), so token k of each shares a
# position embedding and copying is a positional pattern. Same start (the
# first study's plain model, whose positions are then used unchanged), same
# copies (exact, or a tenth of the faces dropped), 6000 steps, a thread each.
#   build/meshlm sweep --config configs/sweeps/reference-aligned-positions-cpu.yaml --parallel 2
sweep:
  base: ../train/generalization-cpu.yaml
  out: sweeps-out/reference-aligned-positions-cpu
  train: [model.tokenizer=edgebreaker, model.encoder.init=generalization-data/encoder, model.encoder.trainable=false,
          train.init=sweeps-out/reference-cpu/runs/plain-unseen, train.probe.greedy=false, train.probe.every=2500,
          model.reference=nearest, model.reference_aligned=true, loader.reference_corrupt_share=0.5, train.steps=6000,
          loader.reference_corruption.max_degrees=0, loader.reference_corruption.max_shift=0,
          loader.reference_corruption.jitter=0.0015]
  eval: {limit: 64, samples: 10000, seed: 0, greedy: false, retrieval: train}
  variants:
    - {name: exact-unseen, train: [loader.reference_corruption.drop_faces=0]}
    - {name: exact-unseen-random, train: [loader.reference_corruption.drop_faces=0], eval: {reference: random}}
    - {name: exact-seen-self, train: [loader.reference_corruption.drop_faces=0],
       eval: {data: generalization-data/meshes/train.h5, limit: 32, reference: self}}
    - {name: light-unseen, train: [loader.reference_corruption.drop_faces=0.1]}
    - {name: light-unseen-random, train: [loader.reference_corruption.drop_faces=0.1], eval: {reference: random}}
    - {name: light-seen-self, train: [loader.reference_corruption.drop_faces=0.1],
       eval: {data: generalization-data/meshes/train.h5, limit: 32, reference: self}}
