#!/bin/sh
# Start-up and whole-process tokenize times of two meshlm binaries, measured
# alternately (before, after, before, ...) so that machine noise falls on
# both; medians of REPS runs. Used for issue 13's "start at once":
#   bench/bench_startup.sh OLD/meshlm build/meshlm [MESH_DIR] [REPS]
set -eu
before=$1
after=$2
meshes=${3:-../shared/corpus/dev}
reps=${4:-7}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

seconds() {  # wall seconds of one run of "$@", output discarded
  /usr/bin/time -f %e -o "$out/t" "$@" > /dev/null 2>&1 || true
  cat "$out/t"
}

median() { sort -n | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

for what in help tokenize; do
  : > "$out/before"
  : > "$out/after"
  for i in $(seq "$reps"); do
    for side in before after; do
      bin=$before
      [ "$side" = after ] && bin=$after
      if [ "$what" = help ]; then
        seconds "$bin" --help >> "$out/$side"
      else
        seconds "$bin" tokenize --method amt --out "$out/tokens.jsonl" "$meshes" >> "$out/$side"
      fi
    done
  done
  b=$(median < "$out/before")
  a=$(median < "$out/after")
  echo "$what: before $b s, after $a s (medians of $reps alternating runs): $(echo "$b $a" | awk '{ printf "%.1fx", $1 / $2 }')"
done
echo "meshes: $meshes ($(find "$meshes" -name '*.obj' | wc -l) OBJ files); cores: $(nproc); OPENBLAS_CORETYPE=${OPENBLAS_CORETYPE:-unset}"
