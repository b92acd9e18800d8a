# Issue 38, part 2: the tokenizations that refer to vertices instead of
# writing them again (edgebreaker's CLERS, bpt with its 32 references) in
# the generalization study's official recipe (configs/train/
# generalization-cpu.yaml, the pretrained encoder frozen), against AMT
# retrained in the same sweep, on the same 349 meshes, at equal CPU-hours:
# AMT's 12000 steps, and for each other tokenization the steps that take
# the same time, from their measured s/step ratio: on an AMD EPYC with
# AVX512_BF16 (2 cores, bfloat16 by train.precision auto), `bench/
# bench_step_ratio.sh configs/train/generalization-cpu.yaml 60 2` with the
# encoder frozen, two alternating rounds: AMT 0.2439 s/step, edgebreaker
# 0.1522 (ratio 0.624: 19230 steps), bpt 0.2107 (0.864: 13890 steps; its
# 4096 block and reference tokens make the LM head larger). Run with
# --parallel 2 (a thread each), which this machine runs faster than one
# two-thread training (0.244 s/step at 2 threads against 0.26-0.28 at 1). Each training also probes its
# first 16 training shapes (seen), so probe.svg shows whether the decoder
# fits what it was shown. Evaluations: sampled (the reference's
# --sampling) and greedy on the 64 unseen shapes, sampled on 32 seen ones,
# with the retrieval row, its paired interval and the hybrid; candidates
# (4 and 16, picked by the input cloud) on the unseen shapes.
#   make generalization-data
#   build/meshlm sweep --config configs/sweeps/connected-cpu.yaml --parallel 2
sweep:
  base: ../train/generalization-cpu.yaml
  out: sweeps-out/connected-cpu
  train: [model.encoder.init=generalization-data/encoder, model.encoder.trainable=false, train.probe.seen_data=train,
          train.probe.greedy=false]
  eval: {limit: 64, samples: 10000, seed: 0, greedy: false, retrieval: train}
  variants:
    - {name: amt-unseen, train: &amt [model.tokenizer=amt, train.steps=12000]}
    - {name: amt-seen, train: *amt, eval: {data: generalization-data/meshes/train.h5, limit: 32}}
    - {name: amt-unseen-greedy, train: *amt, eval: {greedy: true}}
    - {name: amt-unseen-c4, train: *amt, eval: {candidates: 4}}
    - {name: amt-unseen-c16, train: *amt, eval: {candidates: 16}}
    - {name: edgebreaker-unseen, train: &edgebreaker [model.tokenizer=edgebreaker, train.steps=19230]}
    - {name: edgebreaker-seen, train: *edgebreaker, eval: {data: generalization-data/meshes/train.h5, limit: 32}}
    - {name: edgebreaker-unseen-greedy, train: *edgebreaker, eval: {greedy: true}}
    - {name: edgebreaker-unseen-c4, train: *edgebreaker, eval: {candidates: 4}}
    - {name: edgebreaker-unseen-c16, train: *edgebreaker, eval: {candidates: 16}}
    - {name: bpt-unseen, train: &bpt [model.tokenizer=bpt, train.steps=13890]}
    - {name: bpt-seen, train: *bpt, eval: {data: generalization-data/meshes/train.h5, limit: 32}}
    - {name: bpt-unseen-greedy, train: *bpt, eval: {greedy: true}}
    - {name: bpt-unseen-c4, train: *bpt, eval: {candidates: 4}}
    - {name: bpt-unseen-c16, train: *bpt, eval: {candidates: 16}}
