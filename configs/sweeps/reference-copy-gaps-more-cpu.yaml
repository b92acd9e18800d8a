# Issue 41, twelfth try: the ninth try, trained on. The ninth
# (reference-copy-gaps-cpu.yaml: every reference the target with a tenth of
# its faces dropped) was still learning when it stopped (loss 2.38 at step
# 3500, 1.45 at 5300) and copies its own shape far worse than the copier it
# started from (seen shapes with themselves as reference: 6.32 against
# 1.40); the tenth (larger gaps) and the eleventh (neighbours at a small
# share) were worse. Here the same data for 6000 more steps at half the
# learning rate: does a model that copies across gaps better also do
# better on a neighbour?
#   build/meshlm sweep --config configs/sweeps/reference-copy-gaps-more-cpu.yaml
sweep:
  base: ../train/generalization-cpu.yaml
  out: sweeps-out/reference-copy-gaps-more-cpu
  train: [model.tokenizer=edgebreaker, model.encoder.init=generalization-data/encoder, model.encoder.trainable=false,
          train.init=sweeps-out/reference-copy-gaps-cpu/runs/gaps-unseen, train.probe.greedy=false, train.probe.every=3000,
          model.reference=nearest, model.reference_aligned=true, model.reference_lead=1, loader.reference_corrupt_share=1,
          train.steps=6000, train.lr=5.0e-4, train.min_lr=5.0e-5, train.warmup_steps=100,
          loader.reference_corruption.max_degrees=0, loader.reference_corruption.max_shift=0,
          loader.reference_corruption.jitter=0.0015, loader.reference_corruption.drop_faces=0.1]
  eval: {limit: 64, samples: 10000, seed: 0, greedy: false, retrieval: train}
  variants:
    - {name: more-unseen}
    - {name: more-unseen-random, eval: {reference: random}}
    - {name: more-seen-self, eval: {data: generalization-data/meshes/train.h5, limit: 32, reference: self}}
