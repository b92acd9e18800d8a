#!/usr/bin/env bash
# Data-parallel scaling of `meshlm train` on this machine: one process with
# batch 2b and all cores against `meshlm launch --nproc 2` with batch b and
# half the cores each (the same global batch and data), tokens/s from each
# run's metrics.jsonl (mean over its logged intervals after the first).
#   bench/bench_distributed.sh BUILD_DIR TRAIN.h5 [STEPS] [CONFIG]
set -euo pipefail
BUILD=${1:?build folder}
DATA=${2:?training split (.h5)}
STEPS=${3:-30}
CONFIG=${4:-configs/train/tiny.yaml}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
CORES=$(nproc)
COMMON=(train.train_data="$DATA" train.eval_data="${DATA%train.h5}eval.h5" train.steps="$STEPS" train.log_every=5
  train.eval_every=100000 train.checkpoint_every=100000)
rate() { /usr/bin/python3 -c "import json,sys; r=[json.loads(l)['tokens_per_s'] for l in open(sys.argv[1]) if json.loads(l).get('tokens_per_s',0)>0][1:]; print(sum(r)/len(r))" "$1/metrics.jsonl"; }
t0=$(date +%s.%N)
"$BUILD/meshlm" train --quiet --config "$CONFIG" --run-dir "$OUT/one" "${COMMON[@]}" train.batch_size=4 train.threads="$CORES" \
  train.local_ranks=1
t1=$(date +%s.%N)
"$BUILD/meshlm" launch --nproc 2 -- train --quiet --config "$CONFIG" --run-dir "$OUT/two" "${COMMON[@]}" train.batch_size=2 \
  train.threads=$((CORES / 2 > 0 ? CORES / 2 : 1))
t2=$(date +%s.%N)
one=$(rate "$OUT/one"); two=$(rate "$OUT/two")
echo "OPENBLAS_CORETYPE=${OPENBLAS_CORETYPE:-unset} cores=$CORES config=$CONFIG steps=$STEPS global batch 4"
printf "%-28s %12s %10s\n" "setup" "tokens/s" "wall s"
printf "%-28s %12.0f %10.1f\n" "1 process x $CORES threads" "$one" "$(echo "$t1 - $t0" | bc)"
printf "%-28s %12.0f %10.1f\n" "2 processes x $((CORES / 2)) threads" "$two" "$(echo "$t2 - $t1" | bc)"
printf "scaling 1 -> 2 processes: %.2fx tokens/s\n" "$(echo "$two / $one" | bc -l)"
