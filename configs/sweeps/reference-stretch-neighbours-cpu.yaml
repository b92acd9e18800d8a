# Issue 41, fourteenth try (2026-12-25): the eighth try (from the copier,
# half the references the retrieval's neighbours, half copies of the target
# with a tenth of the faces dropped) with each neighbour stretched per axis
# to the target's own cloud (loader.reference_fit: stretch), so that training
# shows what evaluation with --retrieval-fit stretch shows, at half the
# learning rate so that the copy is not washed out as in the eighth.
# Needs the fitted neighbour files beside both splits:
#   build/meshlm neighbours --data generalization-data/meshes/train.h5 --held-out generalization-data/shapes/eval.h5 --retrieval-fit stretch
#   build/meshlm neighbours --data generalization-data/meshes/eval.h5 --references generalization-data/meshes/train.h5 \
#     --held-out generalization-data/shapes/eval.h5 --k 1 --retrieval-fit stretch
#   build/meshlm sweep --config configs/sweeps/reference-stretch-neighbours-cpu.yaml
# The copier: the seventh try (configs/sweeps/reference-copy-long-cpu.yaml),
# stopped once its training loss fell below 0.05.
sweep:
  base: ../train/generalization-cpu.yaml
  out: sweeps-out/reference-stretch-neighbours-cpu
  train: [model.tokenizer=edgebreaker, model.encoder.init=generalization-data/encoder, model.encoder.trainable=false,
          train.init=sweeps-out/reference-copy-long-cpu/runs/copy-long-unseen, train.probe.greedy=false, train.probe.every=4000,
          model.reference=nearest, model.reference_aligned=true, model.reference_lead=1, loader.reference_corrupt_share=0.5,
          loader.reference_fit=stretch, train.steps=4000, train.lr=5.0e-4, train.min_lr=5.0e-5,
          loader.reference_corruption.max_degrees=0, loader.reference_corruption.max_shift=0,
          loader.reference_corruption.jitter=0.0015, loader.reference_corruption.drop_faces=0.1]
  eval: {limit: 64, samples: 10000, seed: 0, greedy: false, retrieval: train, retrieval_fit: stretch}
  variants:
    - {name: stretch-neighbours-unseen}
    - {name: stretch-neighbours-unseen-random, eval: {reference: random}}
    - {name: stretch-neighbours-unseen-unfitted, eval: {retrieval_fit: none}}
    - {name: stretch-neighbours-seen-self, eval: {data: generalization-data/meshes/train.h5, limit: 32, reference: self, retrieval_fit: none}}
