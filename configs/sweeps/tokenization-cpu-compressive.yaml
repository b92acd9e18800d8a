# The compressive tokenizers that followed AMT (bpt, edgebreaker) in the CPU
# tokenization study, beside AMT trained again in the same run: the same data,
# model, seed and equal training tokens as tokenization-cpu.yaml (AMT's tokens
# for 2000 steps), so a shorter sequence buys more passes over the meshes for
# the same compute, and the table says whether the harder grammar costs more
# than that buys. About 3 hours on 2 cores (bpt twice: as first written,
# and with references); a rerun resumes.
#   make sweep-cpu-data CORPUS=../shared/corpus/dev   # or any mesh folder
#   build/meshlm sweep --config configs/sweeps/tokenization-cpu-compressive.yaml
sweep:
  base: ../train/tokenization-cpu.yaml
  out: sweeps-out/tokenization-cpu-compressive
  # edgebreaker's sequences are about half of AMT's here: its 2.56M tokens
  # take about 3700 steps, under the 6000 allowed.
  train: [train.steps=6000, train.max_tokens=2560000]
  eval: {limit: 32, samples: 10000, seed: 0, greedy: true}
  variants:
    # bpt as it was first measured (no references, the most-faces centre),
    # then today's default (32 references, the previous ring's centre).
    - {name: bpt-seen, train: [model.tokenizer=bpt, model.bpt_refs=0, model.bpt_centre=most_faces], eval: {data: sweep-data/tokenization-cpu/train.h5}}
    - {name: bpt-unseen, train: [model.tokenizer=bpt, model.bpt_refs=0, model.bpt_centre=most_faces]}
    - {name: edgebreaker-seen, train: [model.tokenizer=edgebreaker], eval: {data: sweep-data/tokenization-cpu/train.h5}}
    - {name: edgebreaker-unseen, train: [model.tokenizer=edgebreaker]}
    # AMT last: tokenization-cpu.yaml has its rows from an earlier machine.
    - {name: amt-seen, train: [model.tokenizer=amt], eval: {data: sweep-data/tokenization-cpu/train.h5}}
    - {name: amt-unseen, train: [model.tokenizer=amt]}
    - {name: bpt-refs-seen, train: [model.tokenizer=bpt, model.bpt_refs=32], eval: {data: sweep-data/tokenization-cpu/train.h5}}
    - {name: bpt-refs-unseen, train: [model.tokenizer=bpt, model.bpt_refs=32]}
