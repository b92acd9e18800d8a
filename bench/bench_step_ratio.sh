#!/bin/sh
# Seconds per training step of one run config under several override sets,
# alternating, so that equal CPU-hours can be given as steps (a sweep's
# variants that tokenize differently take different times per step).
# Prints the machine, then per round and set the mean s/step over the log
# steps after the first (the first log holds the start-up), and each set's
# mean over rounds as a ratio to the first set's.
#   bench/bench_step_ratio.sh CONFIG STEPS ROUNDS "SET1" "SET2" ...
#   e.g. bench/bench_step_ratio.sh configs/train/generalization-cpu.yaml 60 2 \
#          "model.tokenizer=amt" "model.tokenizer=edgebreaker" "model.tokenizer=bpt"
# A set that starts with bin=PATH runs that meshlm (two builds compared in
# one run: "bin=/tmp/old/meshlm" "bin=build/meshlm"); the others run
# $MESHLM, or build/meshlm.
set -eu
config=$1 steps=$2 rounds=$3
shift 3
bin=${MESHLM:-build/meshlm}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; OPENBLAS_CORETYPE=${OPENBLAS_CORETYPE:-unset}"
r=1
while [ "$r" -le "$rounds" ]; do
  i=0
  for set in "$@"; do
    i=$((i + 1))
    run_bin=$bin overrides=$set
    case $set in bin=*)
      run_bin=${set%% *}
      run_bin=${run_bin#bin=}
      overrides=${set#bin=}
      case $overrides in *" "*) overrides=${overrides#* } ;; *) overrides= ;; esac
    esac
    # shellcheck disable=SC2086  # a set is several overrides
    "$run_bin" train --quiet --config "$config" --run-dir "$work/r$r-s$i" train.steps="$steps" train.log_every=10 \
      train.eval_every=100000 train.checkpoint_every=100000 train.probe.data= $overrides > /dev/null
    /usr/bin/python3 -c "
import json
v = [json.loads(l)['s_per_step'] for l in open('$work/r$r-s$i/metrics.jsonl') if 's_per_step' in l][1:]
print(f'round $r set $i: {sum(v) / len(v):.4f} s/step  ($set)')" | tee -a "$work/means"
  done
  r=$((r + 1))
done
/usr/bin/python3 -c "
import re, collections
m = collections.defaultdict(list)
for line in open('$work/means'):
    s, v = re.match(r'round \d+ set (\d+): ([\d.]+)', line).groups()
    m[int(s)].append(float(v))
base = sum(m[1]) / len(m[1])
for s in sorted(m):
    mean = sum(m[s]) / len(m[s])
    print(f'set {s}: mean {mean:.4f} s/step, ratio to set 1 {mean / base:.3f}')"
