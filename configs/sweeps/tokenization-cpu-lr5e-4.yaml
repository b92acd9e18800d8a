# The CPU tokenization study at lr 5e-4 (cosine to 5e-5) instead of 1e-3:
# at 1e-3 one AMT seed in four chose the wrong first token for most shapes;
# at 5e-4 four seeds of four read their condition
# (tokenization-cpu-seeds-lr5e-4.yaml). Everything else as
# tokenization-cpu.yaml (equal tokens, seen and unseen evaluations).
#   build/meshlm sweep --config configs/sweeps/tokenization-cpu-lr5e-4.yaml --parallel 2 --threads 1
defaults: [tokenization-cpu.yaml]
sweep:
  out: sweeps-out/tokenization-cpu-lr5e-4
  train: [train.steps=4000, train.max_tokens=2560000, train.lr=5.0e-4, train.min_lr=5.0e-5]
