#!/bin/sh
# Two trainings at once on this machine: seconds per step of one run alone
# and of two runs started together, each with train.threads=T (default 0:
# the run's share of the machine, core/machine_share.hpp), under OpenMP wait settings given as NAME=VALUE (or "default": as
# meshlm sets them; "none": libgomp's own). Shows whether two runs share the
# machine or slow each other by spinning.
#   bench/bench_threads.sh [STEPS] [THREADS] [SETTING ...]   (needs sweep-data/tokenization-cpu)
#   e.g. bench/bench_threads.sh 20 2 default OMP_WAIT_POLICY=active OMP_WAIT_POLICY=passive
set -eu
steps=${1:-40}
threads=${2:-0}
shift 2 2>/dev/null || shift $#
[ $# -gt 0 ] || set -- default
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

i=0
for setting in "$@"; do
  i=$((i + 1))
  (
    unset OMP_WAIT_POLICY GOMP_SPINCOUNT
    case $setting in
      default) ;;
      none) export MESHLM_OPENMP_AS_IS=1 ;;
      *) export "${setting?}" ;;
    esac
    alone=$(run "alone-$i")
    run "a-$i" > "$work/a" &
    run "b-$i" > "$work/b"
    wait
    echo "$setting, $threads threads per run: alone $alone s/step; two at once $(cat "$work/a") and $(cat "$work/b") s/step"
  )
done
echo "cores: $(nproc); data: $data; steps: $steps; OPENBLAS_CORETYPE=${OPENBLAS_CORETYPE:-unset}"
