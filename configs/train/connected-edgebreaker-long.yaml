# Issue 38, part 3: the best tokenization of part 2 (edgebreaker, the
# pretrained encoder frozen) trained on toward convergence. It starts from
# every weight of part 2's run (19230 steps of batch 4, 1.25 training hours;
# configs/sweeps/connected-cpu.yaml) with a fresh optimizer and schedule,
# and runs as two one-thread processes (an effective batch of 8), which this
# machine runs at 1.39x the tokens/s of one two-thread process (AMD EPYC, 2
# cores, bfloat16 by train.precision auto: 4484-4535 against 3233-3255
# tokens/s, two alternating rounds of 300 steps). The learning rate, batch
# and model size were chosen by configs/sweeps/connected-fit-search.yaml
# (docs/results/connected-fit.md). Both probes (16 unseen, 16 seen shapes)
# every 2000 steps show whether the decoder fits what it was shown.
#   build/meshlm launch --nproc 2 -- train --config configs/train/connected-edgebreaker-long.yaml \
#     --run-dir runs/connected-edgebreaker-long
defaults: [generalization-cpu.yaml]
model:
  tokenizer: edgebreaker
  encoder: {init: generalization-data/encoder, trainable: false}
train:
  init: sweeps-out/connected-cpu/runs/edgebreaker-unseen/checkpoints/step_19230
  steps: 24000
  lr: 1.0e-3
  min_lr: 1.0e-4
  warmup_steps: 200
  threads: 1
  eval_every: 2000
  checkpoint_every: 500
  probe: {data: generalization-data/meshes/eval.h5, shapes: 16, every: 2000, samples: 2048, greedy: false,
          seen_data: train}
