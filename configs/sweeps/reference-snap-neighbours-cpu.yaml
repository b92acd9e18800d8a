# Issue 41, fifteenth try (2026-12-25): the fourteenth try with each
# neighbour stretched to the target's cloud and then its vertices moved onto
# that cloud (loader.reference_fit: stretch-snap), so that a training
# reference lies as near its target as the stretch-snap lookup lies to an
# unseen shape (4.81 x10^-2, against 6.30 stretched): does the copy survive
# neighbours that near, and do the model's changes then help?
# Needs the fitted neighbour files beside both splits:
#   build/meshlm neighbours --data generalization-data/meshes/train.h5 --held-out generalization-data/shapes/eval.h5 --retrieval-fit stretch-snap
#   build/meshlm neighbours --data generalization-data/meshes/eval.h5 --references generalization-data/meshes/train.h5 \
#     --held-out generalization-data/shapes/eval.h5 --k 1 --retrieval-fit stretch-snap
#   build/meshlm sweep --config configs/sweeps/reference-snap-neighbours-cpu.yaml
# The copier: the seventh try (configs/sweeps/reference-copy-long-cpu.yaml),
# stopped once its training loss fell below 0.05.
sweep:
  base: ../train/generalization-cpu.yaml
  out: sweeps-out/reference-snap-neighbours-cpu
  train: [model.tokenizer=edgebreaker, model.encoder.init=generalization-data/encoder, model.encoder.trainable=false,
          train.init=sweeps-out/reference-copy-long-cpu/runs/copy-long-unseen, train.probe.greedy=false, train.probe.every=4000,
          model.reference=nearest, model.reference_aligned=true, model.reference_lead=1, loader.reference_corrupt_share=0.5,
          loader.reference_fit=stretch-snap, train.steps=4000, train.lr=5.0e-4, train.min_lr=5.0e-5,
          loader.reference_corruption.max_degrees=0, loader.reference_corruption.max_shift=0,
          loader.reference_corruption.jitter=0.0015, loader.reference_corruption.drop_faces=0.1]
  eval: {limit: 64, samples: 10000, seed: 0, greedy: false, retrieval: train, retrieval_fit: stretch-snap}
  variants:
    - {name: snap-neighbours-unseen}
    - {name: snap-neighbours-unseen-random, eval: {reference: random}}
    - {name: snap-neighbours-seen-self, eval: {data: generalization-data/meshes/train.h5, limit: 32, reference: self, retrieval_fit: none}}
