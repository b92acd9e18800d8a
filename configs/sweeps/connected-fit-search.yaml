# Issue 38, part 3, before the long run: learning rate, batch and model size
# for the best tokenization of part 2 (edgebreaker, the pretrained encoder
# frozen), by short runs from scratch, two at a time (--parallel 2, a thread
# each, as the part-2 sweep ran). Each pair costs the same per step, so a pair
# compares at equal CPU time: the learning rates at batch 4; batch 8 (half the
# steps, the same tokens) against the mid model (6 layers of 320, its steps
# from its measured time per step). Read the rows' CD with each run's last
# val_loss and train loss (metrics.jsonl); docs/results/connected-fit.md.
#   make generalization-data
#   build/meshlm sweep --config configs/sweeps/connected-fit-search.yaml --parallel 2
sweep:
  base: ../train/generalization-cpu.yaml
  out: sweeps-out/connected-fit-search
  train: [model.tokenizer=edgebreaker, model.encoder.init=generalization-data/encoder, model.encoder.trainable=false,
          train.probe.data=, train.eval_every=500]
  eval: {limit: 64, samples: 10000, seed: 0, greedy: false}
  variants:
    - {name: lr1e-3, train: [train.steps=2500, train.lr=1.0e-3]}
    - {name: lr3e-3, train: [train.steps=2500, train.lr=3.0e-3]}
    - {name: batch8-lr2e-3, train: [train.steps=1250, train.batch_size=8, train.lr=2.0e-3, train.warmup_steps=100]}
    - {name: mid-lr1e-3, train: [train.steps=1250, train.lr=1.0e-3, train.warmup_steps=100, model.decoder.layers=6,
                                 model.decoder.hidden=320, model.decoder.heads=5, model.decoder.ffn=1280]}
