# Issue 41, third try: the reference made worth reading. As
# reference-init-cpu.yaml's reference arm (started from the first study's
# plain-unseen run), but half of the training references are a corrupted
# copy of the target itself (loader.reference_corrupt_share 0.5 instead of
# 0.1), so that reading the reference lowers the loss from the first steps.
# 6000 steps, under half of that sweep's 12495 (its plain-continued control
# had 1.21 h more; this has about 0.58 h more by the step ratio), to fit a
# session: it asks whether the model now reads its reference (nearest
# against random references), not whether it beats the control at equal
# CPU-hours. Evaluation references are the retrieval's pick, as before,
# never the target. Compared with
# sweeps-out/reference-init-cpu/variants/plain-continued-unseen (and -seen)
# by `meshlm compare`. One training: two threads (--parallel 1).
#   build/meshlm sweep --config configs/sweeps/reference-init-cpu.yaml --parallel 2   (the control)
#   build/meshlm sweep --config configs/sweeps/reference-copy-cpu.yaml
sweep:
  base: ../train/generalization-cpu.yaml
  out: sweeps-out/reference-copy-cpu
  train: [model.tokenizer=edgebreaker, model.encoder.init=generalization-data/encoder, model.encoder.trainable=false,
          train.init=sweeps-out/reference-cpu/runs/plain-unseen, train.probe.greedy=false, train.probe.every=2500,
          model.reference=nearest, loader.reference_corrupt_share=0.5, train.steps=6000]
  eval: {limit: 64, samples: 10000, seed: 0, greedy: false, retrieval: train}
  variants:
    - {name: copy50-unseen}
    - {name: copy50-unseen-random, eval: {reference: random}}
    - {name: copy50-seen, eval: {data: generalization-data/meshes/train.h5, limit: 32}}
