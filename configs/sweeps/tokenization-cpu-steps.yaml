# The CPU tokenization study with equal steps (the paper's setting): every
# tokenization trains the base run's 2000 steps of batch 4, so the
# uncompressed ones (Baseline, Unsort: about twice AMT's tokens per mesh) cost
# about twice the compute. Everything else as tokenization-cpu.yaml.
#   build/meshlm sweep --config configs/sweeps/tokenization-cpu-steps.yaml
defaults: [tokenization-cpu.yaml]
sweep:
  out: sweeps-out/tokenization-cpu-steps
  train: []
