#!/bin/sh
# Two trainings at once on this machine: seconds per step of one run alone
# and of two runs started together, each with train.threads=T (default: all
# cores), under an OpenMP wait policy (active: libgomp's default spin;
# passive: threads sleep at once). Shows whether two runs share the machine
# or slow each other by spinning.
#   bench/bench_threads.sh [STEPS] [THREADS]      (needs sweep-data/tokenization-cpu)
set -eu
steps=${1:-40}
threads=${2:-$(nproc)}
bin=${MESHLM:-build/meshlm}
data=sweep-data/tokenization-cpu
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

run() {  # run NAME: one training, prints its median s/step after the first log
  "$bin" train --quiet --config configs/train/tokenization-cpu.yaml --run-dir "$work/$1" \
    train.steps="$steps" train.log_every=5 train.eval_every=100000 train.checkpoint_every=100000 \
    train.threads="$threads" > /dev/null
  /usr/bin/python3 -c "
import json, statistics, sys
v = [json.loads(l)['s_per_step'] for l in open('$work/$1/metrics.jsonl') if 's_per_step' in l][1:]
print(f'{statistics.median(v):.3f}')"
}

for policy in active passive; do
  export OMP_WAIT_POLICY=$policy
  alone=$(run "alone-$policy")
  run "a-$policy" > "$work/a" &
  run "b-$policy" > "$work/b"
  wait
  echo "OMP_WAIT_POLICY=$policy, $threads threads per run: alone $alone s/step; two at once $(cat "$work/a") and $(cat "$work/b") s/step"
done
echo "cores: $(nproc); data: $data; steps: $steps; OPENBLAS_CORETYPE=${OPENBLAS_CORETYPE:-unset}"
