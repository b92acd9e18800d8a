# The appendix's face-count experiment: one model trained with the face-count
# condition, evaluated with the condition set to 0.6 .. 1.4 x the ground
# truth's face count (read F_Ratio against the scale, with its interval).
# The variants share their train overrides, so the model is trained once. On
# the CPU study's recipe (configs/train/tokenization-cpu.yaml: the tiny AMT
# model memorizing 41 small meshes, 2000 steps, about 15 minutes), evaluated
# on its training shapes (seen) and on held-out ones (unseen), greedy.
#   build/meshlm sweep --config configs/sweeps/face-count.yaml
sweep:
  base: ../train/tokenization-cpu.yaml
  out: sweeps-out/face-count
  train: [model.tokenizer=amt, model.face_count_condition=true]
  eval: {limit: 32, samples: 10000, seed: 0, greedy: true}
  variants:
    - {name: seen-0.6, eval: {faces_scale: 0.6, data: sweep-data/tokenization-cpu/train.h5}}
    - {name: seen-0.8, eval: {faces_scale: 0.8, data: sweep-data/tokenization-cpu/train.h5}}
    - {name: seen-1.0, eval: {faces_scale: 1.0, data: sweep-data/tokenization-cpu/train.h5}}
    - {name: seen-1.2, eval: {faces_scale: 1.2, data: sweep-data/tokenization-cpu/train.h5}}
    - {name: seen-1.4, eval: {faces_scale: 1.4, data: sweep-data/tokenization-cpu/train.h5}}
    - {name: unseen-0.6, eval: {faces_scale: 0.6}}
    - {name: unseen-1.0, eval: {faces_scale: 1.0}}
    - {name: unseen-1.4, eval: {faces_scale: 1.4}}
  # The paper's appendix table (its V2 model, OPT-350M, up to 1600 faces).
  reference:
    source: "MeshAnything V2 (arXiv 2408.02555v3), Table 3 'Experiments on Face Count Condition'"
    rows:
      - {name: scale 0.6, cd: 1.822, v_ratio: 0.902, f_ratio: 0.882}
      - {name: scale 0.8, cd: 1.734, v_ratio: 0.928, f_ratio: 0.912}
      - {name: scale 1.0, cd: 1.768, v_ratio: 1.127, f_ratio: 1.097}
      - {name: scale 1.2, cd: 1.814, v_ratio: 1.282, f_ratio: 1.248}
      - {name: scale 1.4, cd: 1.920, v_ratio: 1.271, f_ratio: 1.252}
