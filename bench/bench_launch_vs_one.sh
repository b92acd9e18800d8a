#!/bin/sh
# One training process using every core against `meshlm launch --nproc N`
# with one thread per rank (batch_size each: N times the batch), and against
# `train.local_ranks=N` (the same N processes sharing batch_size: the same
# batch as one process), alternating rounds, on the same run config and
# overrides: tokens per second of each (metrics.jsonl's, every rank's
# tokens), and their ratios to one process. Issue 38 part 3 and issue 39
# part 2 ask for it on the machine at hand.
#   bench/bench_launch_vs_one.sh CONFIG STEPS ROUNDS [OVERRIDE ...]
#   e.g. bench/bench_launch_vs_one.sh configs/train/generalization-cpu.yaml 300 2 model.tokenizer=edgebreaker \
#          model.encoder.init=generalization-data/encoder model.encoder.trainable=false
set -eu
config=$1 steps=$2 rounds=$3
shift 3
bin=${MESHLM:-build/meshlm}
port=${MESHLM_PORT:-29517}  # not launch's default, which a training beside the benchmark may hold
cores=$(nproc)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $cores cores; OPENBLAS_CORETYPE=${OPENBLAS_CORETYPE:-unset}"
common="--quiet --config $config train.steps=$steps train.log_every=10 train.eval_every=100000 train.checkpoint_every=100000 train.probe.data="
rate() {  # mean tokens/s over the log lines after the first (start-up)
  /usr/bin/python3 -c "
import json
v = [json.loads(l)['tokens_per_s'] for l in open('$1/metrics.jsonl') if 'tokens_per_s' in l][1:]
print(f'{sum(v) / len(v):.0f}')"
}
r=1
while [ "$r" -le "$rounds" ]; do
  # shellcheck disable=SC2086  # the overrides are several words
  "$bin" train $common --run-dir "$work/one-$r" train.threads="$cores" train.local_ranks=1 "$@" > /dev/null
  # shellcheck disable=SC2086
  "$bin" launch --nproc "$cores" --master-port "$port" -- train $common --run-dir "$work/ranks-$r" train.threads=1 "$@" > /dev/null
  # shellcheck disable=SC2086
  "$bin" train $common --run-dir "$work/local-$r" train.threads="$cores" train.local_ranks="$cores" "$@" > /dev/null
  one=$(rate "$work/one-$r") ranks=$(rate "$work/ranks-$r") local=$(rate "$work/local-$r")
  echo "round $r: one process of $cores threads $one tokens/s;" \
    "launch --nproc $cores (1 thread each) $ranks tokens/s, $(/usr/bin/python3 -c "print(f'{$ranks / $one:.2f}')")x;" \
    "train.local_ranks=$cores $local tokens/s, $(/usr/bin/python3 -c "print(f'{$local / $one:.2f}')")x"
  r=$((r + 1))
done
