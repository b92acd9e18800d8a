# Does a lower learning rate make AMT read its condition in every run? The
# study's AMT trained with seeds 0..3 at lr 5e-4 (cosine to 5e-5) instead of
# 1e-3; everything else as tokenization-cpu.yaml, evaluated on the same 32
# seen shapes. At 1e-3 seed 3 chose the wrong first token for 19 of 32
# (tokenization-cpu-seeds.yaml); at 5e-4 it copied all 32.
#   build/meshlm sweep --config configs/sweeps/tokenization-cpu-seeds-lr5e-4.yaml --parallel 2 --threads 1
defaults: [tokenization-cpu.yaml]
sweep:
  out: sweeps-out/tokenization-cpu-seeds-lr5e-4
  variants:
    - {name: amt-lr5e-4-seed0-seen, train: [model.tokenizer=amt, train.lr=5.0e-4, train.min_lr=5.0e-5, train.seed=0], eval: {data: sweep-data/tokenization-cpu/train.h5}}
    - {name: amt-lr5e-4-seed1-seen, train: [model.tokenizer=amt, train.lr=5.0e-4, train.min_lr=5.0e-5, train.seed=1], eval: {data: sweep-data/tokenization-cpu/train.h5}}
    - {name: amt-lr5e-4-seed2-seen, train: [model.tokenizer=amt, train.lr=5.0e-4, train.min_lr=5.0e-5, train.seed=2], eval: {data: sweep-data/tokenization-cpu/train.h5}}
    - {name: amt-lr5e-4-seed3-seen, train: [model.tokenizer=amt, train.lr=5.0e-4, train.min_lr=5.0e-5, train.seed=3], eval: {data: sweep-data/tokenization-cpu/train.h5}}
