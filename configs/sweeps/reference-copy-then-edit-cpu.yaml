# Issue 41, eighth try: copy first, then edit. The seventh try
# (reference-copy-long-cpu.yaml: every reference the target, aligned
# positions, lead 1) learned to copy: its training loss stayed near the
# plain model's for 5500 steps, then fell from 3.5 to 1.3 by step 6300 and
# to 0.005 by step 7800, the phase change the synthetic copy test shows. It
# was stopped at step 8092 and that checkpoint copied aside:
#   cp -r sweeps-out/reference-copy-long-cpu/runs/copy-long-unseen/checkpoints/step_8092 \
#         sweeps-out/reference-copy-long-cpu/copier-step-8092
# This try starts from that copier and trains as the issue asks: the retrieval's neighbours as
# references, with half of the steps a lightly changed copy of the target (a
# tenth of the faces dropped, a fifth of a bin of jitter, no rotation or
# shift), so that copying stays worth keeping while the neighbours teach
# what to change. 6000 steps, as every earlier try after its start.
#   build/meshlm sweep --config configs/sweeps/reference-copy-then-edit-cpu.yaml
sweep:
  base: ../train/generalization-cpu.yaml
  out: sweeps-out/reference-copy-then-edit-cpu
  train: [model.tokenizer=edgebreaker, model.encoder.init=generalization-data/encoder, model.encoder.trainable=false,
          train.init=sweeps-out/reference-copy-long-cpu/copier-step-8092, train.probe.greedy=false, train.probe.every=3000,
          model.reference=nearest, model.reference_aligned=true, model.reference_lead=1, loader.reference_corrupt_share=0.5,
          train.steps=6000, loader.reference_corruption.max_degrees=0, loader.reference_corruption.max_shift=0,
          loader.reference_corruption.jitter=0.0015, loader.reference_corruption.drop_faces=0.1]
  eval: {limit: 64, samples: 10000, seed: 0, greedy: false, retrieval: train}
  variants:
    - {name: edit-unseen}
    - {name: edit-unseen-random, eval: {reference: random}}
    - {name: edit-seen-self, eval: {data: generalization-data/meshes/train.h5, limit: 32, reference: self}}
