# Issue 41, second try: the reference model started from the plain model.
# From scratch (configs/sweeps/reference-cpu.yaml) the reference model did
# not read its reference in 1 training hour and ended worse than plain. Here
# both arms start from that sweep's plain-unseen run (19230 plain steps,
# 1.01 h) and get the same further CPU-hours, a thread each (--parallel 2),
# by the measured s/step ratio 1.539 (bench/results-step-ratio.txt): the
# control continues plain for 19230 steps, the reference model (its new
# position rows and reference embedding fresh, model/model_file.hpp) trains
# 12495. Both with the recipe's schedule again (warmup to lr 1e-3, cosine).
# Evaluations as in reference-cpu.yaml: 64 unseen and 32 seen shapes,
# sampled, the retrieval row, and the reference model with random references.
#   make generalization-data
#   build/meshlm sweep --config configs/sweeps/reference-cpu.yaml --parallel 2   (its plain-unseen run)
#   build/meshlm sweep --config configs/sweeps/reference-init-cpu.yaml --parallel 2
sweep:
  base: ../train/generalization-cpu.yaml
  out: sweeps-out/reference-init-cpu
  train: [model.tokenizer=edgebreaker, model.encoder.init=generalization-data/encoder, model.encoder.trainable=false,
          train.init=sweeps-out/reference-cpu/runs/plain-unseen, train.probe.greedy=false, train.probe.every=2500]
  eval: {limit: 64, samples: 10000, seed: 0, greedy: false, retrieval: train}
  variants:
    - {name: plain-continued-unseen, train: &plain [train.steps=19230]}
    - {name: reference-init-unseen, train: &reference [model.reference=nearest, train.steps=12495]}
    - {name: reference-init-unseen-random, train: *reference, eval: {reference: random}}
    - {name: plain-continued-seen, train: *plain, eval: {data: generalization-data/meshes/train.h5, limit: 32}}
    - {name: reference-init-seen, train: *reference, eval: {data: generalization-data/meshes/train.h5, limit: 32}}
