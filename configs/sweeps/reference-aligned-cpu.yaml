# Issue 41, fourth try: copies the model can line up with its target. The
# third try's copies (reference-copy-cpu.yaml) were rotated up to 15 degrees,
# shifted and jittered by about a bin, so that nearly every coordinate token
# and the vertex order differed from the target's; `eval --reference self`
# (the exact target as reference, training shapes) then scored as the
# nearest reference did: the model never learned to read. Here the copies
# stand in the target's frame: no rotation or shift, a jitter of a fifth of
# a bin, and either no other change (exact) or a tenth of the faces dropped
# (light). Both arms start from the same plain model as the third try, with
# half the references copies, 6000 steps each, one thread each
# (--parallel 2). Compared with reference-copy-cpu's copy50 and with
# reference-init-cpu's plain-continued control by `meshlm compare`.
#   build/meshlm sweep --config configs/sweeps/reference-aligned-cpu.yaml --parallel 2
sweep:
  base: ../train/generalization-cpu.yaml
  out: sweeps-out/reference-aligned-cpu
  train: [model.tokenizer=edgebreaker, model.encoder.init=generalization-data/encoder, model.encoder.trainable=false,
          train.init=sweeps-out/reference-cpu/runs/plain-unseen, train.probe.greedy=false, train.probe.every=2500,
          model.reference=nearest, loader.reference_corrupt_share=0.5, train.steps=6000,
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
