# Issue 21's study: does a pretrained encoder (occupancy, as Michelangelo's
# ShapeVAE; frozen as MeshAnything V2 trains, or fine-tuned) let the tiny
# model answer shapes it never saw better than an encoder trained from
# scratch with the decoder, and better than looking up the nearest training
# mesh (the retrieval row)? Held-out shapes are held out of the encoder's
# pretraining too (make generalization-data takes them from its eval split).
# The face-count condition is on (as the paper's V2 model), so the Table 3
# rows below are evaluations of the same trainings.
# Each training is 12000 steps (frozen: 0.46 s/step, 1.5 hours on 2 cores;
# scratch, whose encoder also trains, 0.49 s/step, 1.6 hours; fine-tuned 0.54
# s/step, 1.8 hours); a rerun resumes.
#   make generalization-data
#   build/meshlm sweep --config configs/sweeps/generalization-cpu.yaml
sweep:
  base: ../train/generalization-cpu.yaml
  out: sweeps-out/generalization-cpu
  eval: {limit: 64, samples: 10000, seed: 0, greedy: true, retrieval: train}
  variants:
    # Each encoder's overrides are named once (&name) and reused (*name):
    # variants with the same train list share one training.
    - {name: frozen-unseen, train: &frozen [model.encoder.init=generalization-data/encoder, model.encoder.trainable=false]}
    - {name: frozen-seen, train: *frozen,
       eval: {data: generalization-data/meshes/train.h5, limit: 32}}
    - {name: scratch-unseen, train: &scratch [model.encoder.trainable=true]}
    - {name: scratch-seen, train: *scratch, eval: {data: generalization-data/meshes/train.h5, limit: 32}}
    - {name: finetuned-unseen, train: &finetuned [model.encoder.init=generalization-data/encoder, model.encoder.trainable=true]}
    - {name: finetuned-seen, train: *finetuned,
       eval: {data: generalization-data/meshes/train.h5, limit: 32}}
    # The paper's Table 3 on each training: the face-count condition set to
    # 0.6 .. 1.4 x each unseen shape's count (1.0 is the unseen row above).
    # Evaluations only: they share the trainings above. Greedy on the frozen
    # training (measured first); sampled on all three below.
    - {name: frozen-unseen-x0.6, train: *frozen, eval: {faces_scale: 0.6}}
    - {name: frozen-unseen-x0.8, train: *frozen, eval: {faces_scale: 0.8}}
    - {name: frozen-unseen-x1.2, train: *frozen, eval: {faces_scale: 1.2}}
    - {name: frozen-unseen-x1.4, train: *frozen, eval: {faces_scale: 1.4}}
    # Sampled (top-k 50, top-p 0.95, as the reference's --sampling; its
    # default is greedy) instead of greedy: the frozen run's probes ran to
    # the length limit on 15 of 16 unseen shapes at step 3000, greedy loops
    # that sampling may leave.
    # It does (frozen: 0 of 64 at the limit, against 41 greedy), so Table 3
    # is also measured sampled, and the two extra seeds show how much of a
    # sampled row is the draw rather than the model.
    - {name: frozen-unseen-sampled, train: *frozen, eval: {greedy: false}}
    - {name: frozen-seen-sampled, train: *frozen, eval: {greedy: false, data: generalization-data/meshes/train.h5, limit: 32}}
    - {name: frozen-unseen-sampled-x0.6, train: *frozen, eval: {greedy: false, faces_scale: 0.6}}
    - {name: frozen-unseen-sampled-x0.8, train: *frozen, eval: {greedy: false, faces_scale: 0.8}}
    - {name: frozen-unseen-sampled-x1.2, train: *frozen, eval: {greedy: false, faces_scale: 1.2}}
    - {name: frozen-unseen-sampled-x1.4, train: *frozen, eval: {greedy: false, faces_scale: 1.4}}
    - {name: scratch-unseen-sampled, train: *scratch, eval: {greedy: false}}
    - {name: scratch-seen-sampled, train: *scratch, eval: {greedy: false, data: generalization-data/meshes/train.h5, limit: 32}}
    - {name: scratch-unseen-sampled-x0.6, train: *scratch, eval: {greedy: false, faces_scale: 0.6}}
    - {name: scratch-unseen-sampled-x0.8, train: *scratch, eval: {greedy: false, faces_scale: 0.8}}
    - {name: scratch-unseen-sampled-x1.2, train: *scratch, eval: {greedy: false, faces_scale: 1.2}}
    - {name: scratch-unseen-sampled-x1.4, train: *scratch, eval: {greedy: false, faces_scale: 1.4}}
    - {name: finetuned-unseen-sampled, train: *finetuned, eval: {greedy: false}}
    - {name: finetuned-seen-sampled, train: *finetuned, eval: {greedy: false, data: generalization-data/meshes/train.h5, limit: 32}}
    - {name: finetuned-unseen-sampled-x0.6, train: *finetuned, eval: {greedy: false, faces_scale: 0.6}}
    - {name: finetuned-unseen-sampled-x0.8, train: *finetuned, eval: {greedy: false, faces_scale: 0.8}}
    - {name: finetuned-unseen-sampled-x1.2, train: *finetuned, eval: {greedy: false, faces_scale: 1.2}}
    - {name: finetuned-unseen-sampled-x1.4, train: *finetuned, eval: {greedy: false, faces_scale: 1.4}}
    - {name: frozen-unseen-sampled-seed1, train: *frozen, eval: {greedy: false, seed: 1}}
    - {name: frozen-unseen-sampled-seed2, train: *frozen, eval: {greedy: false, seed: 2}}
    # The paper's practical claim on shapes the model never saw: Baseline
    # (9 tokens a face) against AMT at equal CPU-hours. Baseline's step took
    # 1.8x AMT's here (0.88 against 0.48 s/step, frozen encoder, packed,
    # steps 20..60 of two alternating pairs of runs), so 6700 steps against
    # AMT's 12000. The encoder as the study's best variant: frozen, the
    # official recipe (sampled CD 14.70 against fine-tuned's 15.65 and
    # scratch's 18.12, condition accuracy 0.52 against 0.33 and 0.19).
    - {name: baseline-frozen-unseen, train: &baseline [model.encoder.init=generalization-data/encoder, model.encoder.trainable=false,
       model.tokenizer=naive, model.max_seq_ratio=1.0, loader.max_seq_ratio=1.01, train.steps=6700]}
    - {name: baseline-frozen-unseen-sampled, train: *baseline, eval: {greedy: false}}
  reference:
    source: "MeshAnything V2 (arXiv 2408.02555v3), Table 3 'Experiments on Face Count Condition' (its V2 model, OPT-350M, up to 1600 faces)"
    rows:
      - {name: scale 0.6, cd: 1.822, v_ratio: 0.902, f_ratio: 0.882}
      - {name: scale 0.8, cd: 1.734, v_ratio: 0.928, f_ratio: 0.912}
      - {name: scale 1.0, cd: 1.768, v_ratio: 1.127, f_ratio: 1.097}
      - {name: scale 1.2, cd: 1.814, v_ratio: 1.282, f_ratio: 1.248}
      - {name: scale 1.4, cd: 1.920, v_ratio: 1.271, f_ratio: 1.252}
