# Issue 41: retrieve and edit. The best plain recipe of issue 38 (edgebreaker
# in configs/train/generalization-cpu.yaml, the pretrained encoder frozen)
# against the same recipe with model.reference: nearest (each training mesh
# shown one of its 3 nearest other training meshes, or in 10% of samples a
# corrupted copy of itself, before its own tokens), trained at once, a thread
# each (--parallel 2), at equal CPU-hours by the measured s/step ratio: on an
# AMD EPYC (2 cores, one thread each) `bench/bench_step_ratio.sh` gave 0.1758
# s/step plain against 0.2705 with the reference (1.539,
# bench/results-step-ratio.txt): plain keeps part 2's 19230 steps (issue 38,
# configs/sweeps/connected-cpu.yaml), the reference model 19230 / 1.539 =
# 12495. Evaluations on the 64 unseen and
# 32 seen shapes, sampled, with the retrieval row (whose pick is the
# reference model's reference) and its paired interval; the reference model
# also with random references (does it read its reference?).
#   make generalization-data   (also writes the meshes' neighbours files)
#   build/meshlm sweep --config configs/sweeps/reference-cpu.yaml --parallel 2
sweep:
  base: ../train/generalization-cpu.yaml
  out: sweeps-out/reference-cpu
  train: [model.tokenizer=edgebreaker, model.encoder.init=generalization-data/encoder, model.encoder.trainable=false,
          train.probe.greedy=false, train.probe.every=2500]
  eval: {limit: 64, samples: 10000, seed: 0, greedy: false, retrieval: train}
  variants:
    - {name: plain-unseen, train: &plain [train.steps=19230]}
    - {name: reference-unseen, train: &reference [model.reference=nearest, train.steps=12495]}
    - {name: reference-unseen-random, train: *reference, eval: {reference: random}}
    - {name: plain-seen, train: *plain, eval: {data: generalization-data/meshes/train.h5, limit: 32}}
    - {name: reference-seen, train: *reference, eval: {data: generalization-data/meshes/train.h5, limit: 32}}
