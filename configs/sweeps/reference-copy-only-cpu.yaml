# Issue 41, sixth try: can this decoder learn to copy at all? As the fifth
# try's exact arm (reference-aligned-positions-cpu.yaml: aligned positions,
# copies in the target's frame), but every training reference is the target
# itself with no change, so that copying is always right and its gradient
# the strongest it can be, and with model.reference_lead: 1, so that the
# reference's token at a query's own position is the one it writes next.
# (The same with lead 0 had not moved the loss after 1250 steps: 3.92,
# as the plain model's.) Evaluated with the retrieval's pick on unseen
# shapes (a model that copies lands near retrieval) and with each training
# shape itself (a model that copies lands near the floor).
#   build/meshlm sweep --config configs/sweeps/reference-copy-only-cpu.yaml --threads 1
sweep:
  base: ../train/generalization-cpu.yaml
  out: sweeps-out/reference-copy-only-cpu
  train: [model.tokenizer=edgebreaker, model.encoder.init=generalization-data/encoder, model.encoder.trainable=false,
          train.init=sweeps-out/reference-cpu/runs/plain-unseen, train.probe.greedy=false, train.probe.every=3000,
          model.reference=nearest, model.reference_aligned=true, model.reference_lead=1, loader.reference_corrupt_share=1, train.steps=6000,
          loader.reference_corruption.max_degrees=0, loader.reference_corruption.max_shift=0,
          loader.reference_corruption.jitter=0, loader.reference_corruption.drop_faces=0]
  eval: {limit: 64, samples: 10000, seed: 0, greedy: false, retrieval: train}
  variants:
    - {name: copy-only-unseen}
    - {name: copy-only-seen-self, eval: {data: generalization-data/meshes/train.h5, limit: 32, reference: self}}
