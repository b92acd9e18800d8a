# Issue 41, thirteenth try: copies stretched per axis. The retrieval's pick
# is mostly a mesh of the target's kind in other proportions: choosing, by
# the input cloud alone, the per-axis stretch (0.8..1.25) of the retrieved
# mesh that lies nearest the cloud lowers its CD on nearly every unseen
# shape (docs/results/reference.md). A stretch keeps every coordinate's
# order, so the copy keeps its tokens' structure (the positional copy of
# the seventh try survives it, where the eighth try's neighbours broke it)
# and only the coordinate values must move toward the cloud. Every
# reference is the target stretched by up to 1.25 per axis, a fifth of a
# bin of jitter; one arm from the copier (no faces dropped), one from the
# ninth try's gapped copier (a tenth of the faces dropped too). 6000 steps,
# one thread each.
#   build/meshlm sweep --config configs/sweeps/reference-stretch-cpu.yaml --parallel 2
sweep:
  base: ../train/generalization-cpu.yaml
  out: sweeps-out/reference-stretch-cpu
  train: [model.tokenizer=edgebreaker, model.encoder.init=generalization-data/encoder, model.encoder.trainable=false,
          train.probe.greedy=false, train.probe.every=3000,
          model.reference=nearest, model.reference_aligned=true, model.reference_lead=1, loader.reference_corrupt_share=1,
          train.steps=6000, loader.reference_corruption.max_degrees=0, loader.reference_corruption.max_shift=0,
          loader.reference_corruption.jitter=0.0015, loader.reference_corruption.max_scale=0.25]
  eval: {limit: 64, samples: 10000, seed: 0, greedy: false, retrieval: train}
  variants:
    - {name: stretch-unseen, train: [train.init=sweeps-out/reference-copy-long-cpu/copier-step-8092, loader.reference_corruption.drop_faces=0]}
    - {name: stretch-unseen-random, train: [train.init=sweeps-out/reference-copy-long-cpu/copier-step-8092, loader.reference_corruption.drop_faces=0],
       eval: {reference: random}}
    - {name: stretch-gaps-unseen, train: [train.init=sweeps-out/reference-copy-gaps-cpu/runs/gaps-unseen, loader.reference_corruption.drop_faces=0.1]}
    - {name: stretch-gaps-unseen-random, train: [train.init=sweeps-out/reference-copy-gaps-cpu/runs/gaps-unseen, loader.reference_corruption.drop_faces=0.1],
       eval: {reference: random}}
