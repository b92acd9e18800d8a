# Issue 41, ninth try: copies with gaps. The seventh try's copier copies by
# position (lead 1: the reference's token at the query's own position is
# the next one), which a neighbour breaks at its first face that differs;
# the eighth try, half neighbours and half light copies from that copier,
# lost the copy altogether (seen shapes with themselves as reference: 9.63
# against the copier's 1.40). Here every reference is the target with a
# tenth of its faces dropped (and a fifth of a bin of jitter), so that
# copying pays only for a model that finds its place in the reference
# again after each gap, and writes the missing faces from the cloud: the
# smallest edit there is. Starts from the copier, 6000 steps.
#   build/meshlm sweep --config configs/sweeps/reference-copy-gaps-cpu.yaml
sweep:
  base: ../train/generalization-cpu.yaml
  out: sweeps-out/reference-copy-gaps-cpu
  train: [model.tokenizer=edgebreaker, model.encoder.init=generalization-data/encoder, model.encoder.trainable=false,
          train.init=sweeps-out/reference-copy-long-cpu/copier-step-8092, train.probe.greedy=false, train.probe.every=3000,
          model.reference=nearest, model.reference_aligned=true, model.reference_lead=1, loader.reference_corrupt_share=1,
          train.steps=6000, loader.reference_corruption.max_degrees=0, loader.reference_corruption.max_shift=0,
          loader.reference_corruption.jitter=0.0015, loader.reference_corruption.drop_faces=0.1]
  eval: {limit: 64, samples: 10000, seed: 0, greedy: false, retrieval: train}
  variants:
    - {name: gaps-unseen}
    - {name: gaps-unseen-random, eval: {reference: random}}
    - {name: gaps-seen-self, eval: {data: generalization-data/meshes/train.h5, limit: 32, reference: self}}
