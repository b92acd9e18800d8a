# Training-run variance of the CPU tokenization study: AMT, the study's
# target, trained again with other seeds (model initialization, batch order,
# point sampling) and evaluated on the same 32 seen shapes. The study's
# intervals cover eval samples of one training run; these rows show how much
# a second and third run differ. Everything else as tokenization-cpu.yaml.
#   build/meshlm sweep --config configs/sweeps/tokenization-cpu-seeds.yaml
defaults: [tokenization-cpu.yaml]
sweep:
  out: sweeps-out/tokenization-cpu-seeds
  variants:
    - {name: amt-seed1-seen, train: [model.tokenizer=amt, train.seed=1], eval: {data: sweep-data/tokenization-cpu/train.h5}}
    - {name: amt-seed2-seen, train: [model.tokenizer=amt, train.seed=2], eval: {data: sweep-data/tokenization-cpu/train.h5}}
    - {name: amt-seed3-seen, train: [model.tokenizer=amt, train.seed=3], eval: {data: sweep-data/tokenization-cpu/train.h5}}
