# The paper's Table 1 (tokenization ablation) at CPU scale, with equal
# training tokens: every tokenization gets the same token budget
# (train.max_tokens), so a compressed one sees more meshes for the same
# compute, the paper's practical claim. The tiny model memorizes 41 small real
# meshes (no augmentation); each variant is evaluated on 32 of those training
# shapes (seen, generated from their own point clouds) and on 32 held-out
# shapes (unseen), greedy decoding, with condition accuracy and 95% bootstrap
# intervals. About 1.5 hours on 2 cores; a rerun resumes.
#   make sweep-cpu-data CORPUS=../shared/corpus/dev   # or any mesh folder
#   build/meshlm sweep --config configs/sweeps/tokenization-cpu.yaml
# The same study with equal steps (the paper's setting): tokenization-cpu-steps.yaml.
sweep:
  base: ../train/tokenization-cpu.yaml
  out: sweeps-out/tokenization-cpu
  # AMT's training tokens for 2000 steps of batch 4 on this data (measured:
  # 52554 tokens in 41 steps, 4 epochs of the 41 training meshes; 0.42 s/step).
  train: [train.steps=4000, train.max_tokens=2560000]
  eval: {limit: 32, samples: 10000, seed: 0, greedy: true}
  variants:
    # AMT first: its rows (the study's target) appear after its training.
    - {name: amt-seen, train: [model.tokenizer=amt], eval: {data: sweep-data/tokenization-cpu/train.h5}}
    - {name: amt-unseen, train: [model.tokenizer=amt]}
    - {name: amt-swap-seen, train: [model.tokenizer=amt_swap], eval: {data: sweep-data/tokenization-cpu/train.h5}}
    - {name: amt-swap-unseen, train: [model.tokenizer=amt_swap]}
    - {name: polygen-amt-seen, train: [model.tokenizer=polygen_amt], eval: {data: sweep-data/tokenization-cpu/train.h5}}
    - {name: polygen-amt-unseen, train: [model.tokenizer=polygen_amt]}
    # Without compression a sequence is 9F tokens: positions and the
    # loader's ratio filter must allow ratio 1.
    - {name: baseline-seen, train: [model.tokenizer=naive, model.max_seq_ratio=1.0, loader.max_seq_ratio=1.01],
       eval: {data: sweep-data/tokenization-cpu/train.h5}}
    - {name: baseline-unseen, train: [model.tokenizer=naive, model.max_seq_ratio=1.0, loader.max_seq_ratio=1.01]}
    - {name: unsort-seen, train: [model.tokenizer=unsort, model.max_seq_ratio=1.0, loader.max_seq_ratio=1.01],
       eval: {data: sweep-data/tokenization-cpu/train.h5}}
    - {name: unsort-unseen, train: [model.tokenizer=unsort, model.max_seq_ratio=1.0, loader.max_seq_ratio=1.01]}
  # The paper's numbers for the same comparison (OPT-125M, Objaverse meshes
  # of at most 400 faces, 10K samples; its perplexity is training perplexity).
  reference:
    source: "MeshAnything V2 (arXiv 2408.02555v3), Table 2 'Comparison of Tokenization Methods'"
    rows:
      - {name: Baseline, cd: 2.478, ecd: 18.21, nc: 0.893, num_v: 95.4, num_f: 178.9, v_ratio: 0.974, f_ratio: 0.940, s_ratio: 1.000, perplexity: 1.150}
      - {name: Unsort, cd: 8.151, ecd: 31.86, nc: 0.794, num_v: 117.4, num_f: 213.1, v_ratio: 1.189, f_ratio: 1.219, s_ratio: 1.000, perplexity: 1.234}
      - {name: PolyGen(AMT), cd: 3.226, ecd: 22.97, nc: 0.872, num_v: 93.2, num_f: 172.2, v_ratio: 0.928, f_ratio: 0.936, s_ratio: 0.372, perplexity: 1.589}
      - {name: AMT, cd: 2.348, ecd: 19.33, nc: 0.904, num_v: 102.7, num_f: 187.1, v_ratio: 1.013, f_ratio: 0.983, s_ratio: 0.492, perplexity: 1.363}
      - {name: AMT(Swap), cd: 2.517, ecd: 19.86, nc: 0.913, num_v: 110.8, num_f: 198.9, v_ratio: 1.098, f_ratio: 1.102, s_ratio: 0.455, perplexity: 1.416}
