#!/usr/bin/env bash
# Copies a sweep's small result files into the repository, so that a study
# outlives the machine its run folders were on: each finished evaluation's
# summary.json, summary.md and samples.csv, each run's probe*.jsonl and
# done.json, and the sweep's results.md. Meshes, checkpoints and logs stay.
#   scripts/keep_results.sh SWEEP_OUT DEST     (e.g. sweeps-out/connected-cpu docs/results/connected)
set -euo pipefail
src=${1:?SWEEP_OUT}
dest=${2:?DEST}
mkdir -p "$dest"
n=0
for f in "$src"/variants/*/summary.json; do
  [ -e "$f" ] || continue
  v=$(basename "$(dirname "$f")")
  mkdir -p "$dest/variants/$v"
  for k in summary.json summary.md samples.csv; do
    [ -e "$src/variants/$v/$k" ] && cp "$src/variants/$v/$k" "$dest/variants/$v/"
  done
  n=$((n + 1))
done
for r in "$src"/runs/*/; do
  [ -d "$r" ] || continue
  run=$(basename "$r")
  for f in "$r"probe*.jsonl "$r"done.json "$r"probe.svg; do
    [ -e "$f" ] || continue
    mkdir -p "$dest/runs/$run"
    cp "$f" "$dest/runs/$run/"
  done
done
[ -e "$src/results.md" ] && cp "$src/results.md" "$dest/"
echo "keep_results: $n evaluations and the runs' probe records from $src in $dest"
