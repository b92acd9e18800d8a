# Issue 38, part 5: post-training on the model's own best samples
# (rejection-sampling fine-tuning) against simply continuing the supervised
# training, at equal CPU-hours. Both arms start from every weight of
# reference-init-cpu's plain-continued-unseen run (the best plain model on
# this machine: 2.2 h, unseen CD 9.76) with a fresh optimizer and the same
# schedule. The post-training arm trains on the mixed file that
#   meshlm self-sample --checkpoint sweeps-out/reference-init-cpu/runs/plain-continued-unseen \
#     --prompts generalization-data/shapes/train.h5 --real generalization-data/meshes/train.h5 \
#     --held-out generalization-data/meshes/eval.h5 generalization-data/shapes/eval.h5 \
#     --candidates 8 --out generalization-data/self-sample/train.h5
# writes (the 349 real meshes and each training cloud's best of 8 samples,
# soups dropped; one thread: --threads 1). The control gets the sampling's
# core-seconds as extra steps, estimated before they were measured:
# 12000 + 6200 steps (measured: 855 s sampling + 2858 s post-training
# against the control's 3996 s; docs/results/self-sample.md).
#   build/meshlm sweep --config configs/sweeps/self-sample-cpu.yaml --threads 1 --variants control-unseen,control-seen
#   (the self-sample command above with --threads 1, at the same time)
#   build/meshlm sweep --config configs/sweeps/self-sample-cpu.yaml --threads 1 --variants self-unseen,self-seen
sweep:
  base: ../train/generalization-cpu.yaml
  out: sweeps-out/self-sample-cpu
  train: [model.tokenizer=edgebreaker, model.encoder.init=generalization-data/encoder, model.encoder.trainable=false,
          train.init=sweeps-out/reference-init-cpu/runs/plain-continued-unseen, train.lr=5.0e-4, train.min_lr=5.0e-5,
          train.probe.greedy=false, train.probe.every=3000]
  # Retrieval from the real meshes in both arms (the mixed file holds the samples too).
  eval: {limit: 64, samples: 10000, seed: 0, greedy: false, retrieval: generalization-data/meshes/train.h5}
  variants:
    - {name: control-unseen, train: &control [train.steps=18200]}
    - {name: self-unseen, train: &self [train.train_data=generalization-data/self-sample/train.h5, train.steps=12000]}
    - {name: control-seen, train: *control, eval: {data: generalization-data/meshes/train.h5, limit: 32}}
    - {name: self-seen, train: *self, eval: {data: generalization-data/meshes/train.h5, limit: 32}}
