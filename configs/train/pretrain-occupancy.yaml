# Encoder pretraining (Michelangelo's ShapeVAE recipe at CPU scale): the tiny
# model's point encoder, with its geometry decoder, learns occupancy of the
# corpus's shapes; the mesh decoder is not run. A mesh-training run then starts
# from it with model.encoder.init=RUN (frozen: encoder.trainable false, as the
# official recipe; or fine-tuned). Data: `make pretrain-data` (make corpus's
# meshes with occupancy samples, 20% held out).
#   build/meshlm train --config configs/train/pretrain-occupancy.yaml --run-dir runs/pretrain
#   build/meshlm eval-occupancy --checkpoint runs/pretrain --data pretrain-data/corpus/eval.h5 --out runs/pretrain-eval
defaults: [tiny.yaml]
model:
  # Point queries: at 1500 steps, val IoU 0.410 against 0.389 with learned
  # queries (docs/results/pretraining.md).
  encoder: {trainable: true, occupancy_decoder: true, point_queries: true}
train:
  objective: occupancy
  # 1024 of each shape's 4096 stored queries per step (512 uniform, 512 near).
  # near_weight 1, not Michelangelo's 0.1: its shapes are solids, the corpus's
  # are mostly open surfaces whose watertight version is a thin shell (eval
  # split: median 1.7% of the uniform queries inside, 32% of shapes under 1%,
  # near queries 53% inside). With 0.1 the uniform term taught "all outside"
  # (IoU 0.000 at step 500); the shape is in the near queries.
  # The posterior mean is decoded while training, as scoring and the mesh
  # decoder read it (sample_posterior: true is Michelangelo's way).
  occupancy: {near_weight: 1.0, kl_weight: 1.0e-3, queries: 1024, sample_posterior: false}
  train_data: pretrain-data/corpus/train.h5
  eval_data: pretrain-data/corpus/eval.h5
  steps: 10000  # 75 minutes of training here (4487 s, 2 cores)
  batch_size: 8
  points: 1024  # as the tiny mesh runs feed
  lr: 1.0e-3  # 8 corpus shapes, mean decoded, no augmentation: 2e-3 gave IoU 0.91 at step 600
  warmup_start_lr: 1.0e-6
  min_lr: 1.0e-4
  warmup_steps: 200
  eval_every: 500
  eval_batches: 16
  checkpoint_every: 500
  keep_last: 2
  # float32 on every CPU, so that make generalization-data makes the same
  # encoder everywhere: bfloat16 bought this objective nothing where it had
  # units for it (docs/benchmarks.md), and the mesh runs freeze its weights.
  precision: float32
loader:
  # The loader's reference augmentation: the encoder learns shapes, not poses.
  augment: {enabled: true, scale_min: 0.75, scale_max: 1.25, rotate: true, shift_scale: 0.1}
