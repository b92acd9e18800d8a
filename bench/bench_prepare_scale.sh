#!/bin/sh
# Peak memory and time of `meshlm prepare` as the number of inputs grows:
# for each count, that many sheared copies of a prepared dataset's meshes
# (build/bench/scale_inputs), prepared from scratch with the given config.
#   bench/bench_prepare_scale.sh MESHLM DATASET.h5 "1000 5000 20000" [WORK_DIR] [OVERRIDES...]
# e.g. bench/bench_prepare_scale.sh build/meshlm pretrain-data/corpus/train.h5 "1000 5000 20000"
set -eu
meshlm=$1
dataset=$2
counts=$3
work=${4:-/tmp/meshlm-bench-prepare-scale}
shift 3
[ $# -gt 0 ] && shift
inputs_tool=$(dirname "$0")/../build/bench/scale_inputs
[ -x "$inputs_tool" ] || inputs_tool=build/bench/scale_inputs
mkdir -p "$work"
echo "meshlm: $meshlm; inputs: copies of $dataset; config: configs/data/default.yaml $*"
echo "OPENBLAS_CORETYPE=${OPENBLAS_CORETYPE:-unset}; $(nproc) cores"
printf '%8s %8s %10s %14s %14s\n' inputs kept seconds "ms per input" "peak RSS MB"
for n in $counts; do
  rm -rf "$work/in-$n" "$work/out-$n"
  "$inputs_tool" "$dataset" "$n" "$work/in-$n" > /dev/null
  /usr/bin/time -f '%M %e' -o "$work/time-$n" "$meshlm" prepare --quiet --config configs/data/default.yaml \
    --input "$work/in-$n" --out "$work/out-$n" "$@" > "$work/log-$n" 2>&1
  read -r rss_kb seconds < "$work/time-$n"
  kept=$(sed -n 's/^  "kept": \([0-9]*\),$/\1/p' "$work/out-$n/report.json")
  awk -v n="$n" -v k="$kept" -v s="$seconds" -v m="$rss_kb" \
    'BEGIN { printf "%8d %8d %10.1f %14.2f %14.1f\n", n, k, s, 1000 * s / n, m / 1024 }'
  rm -rf "$work/in-$n" "$work/out-$n/work"
done
