#!/usr/bin/env bash
# The main job on the bundled default data: fetch real artist meshes from two
# Debian data packages (minetest-data, minetest-mod-pipeworks; see README for
# licences), tokenize them with all seven methods and print the S_Ratio
# comparison, prepare the small ones into HDF5 datasets, train the tiny model
# until it reproduces its training meshes, and evaluate it twice: on those
# meshes (seen: generated from their own point clouds) and on held-out ones
# (unseen: what a tiny model trained on a dozen meshes does with a new shape).
set -euo pipefail
BUILD_DIR=${1:-build}
OUT=${2:-demo-out}
PACKAGES=(minetest-data minetest-mod-pipeworks)

mkdir -p "$OUT/debs" "$OUT/assets"
if [ -z "$(find "$OUT/assets" -name '*.obj' -print -quit)" ]; then
  echo "demo: fetching ${PACKAGES[*]} (meshes only, nothing is installed)"
  (cd "$OUT/debs" && { apt-get download "${PACKAGES[@]}" >/dev/null 2>&1 ||
    { [ "$(id -u)" -eq 0 ] && apt-get update -qq && apt-get download "${PACKAGES[@]}" >/dev/null 2>&1; } ||
    { echo "demo: apt-get download ${PACKAGES[*]} failed; run 'apt-get update' and retry" >&2; exit 1; }; })
  for deb in "$OUT"/debs/*.deb; do
    dpkg-deb -x "$deb" "$OUT/debs/extracted"
  done
  find "$OUT/debs/extracted" -iname '*.obj' -exec cp {} "$OUT/assets/" \;
fi
echo "demo: $(find "$OUT/assets" -name '*.obj' | wc -l) meshes in $OUT/assets"

"$BUILD_DIR/meshlm" tokenize --method all --out "$OUT/tokens.jsonl" "$OUT/assets" | tee "$OUT/report.txt"
"$BUILD_DIR/meshlm" detokenize --method amt --out "$OUT/decoded" "$OUT/tokens.jsonl"
# Meshes of 40..200 faces: a dozen for training, three held out.
"$BUILD_DIR/meshlm" prepare --quiet --config configs/data/default.yaml --input "$OUT/assets" --out "$OUT/prepared" \
  data.eval_size=3 data.max_faces=200
# A fresh run each time: the demo owns demo-out/run.
rm -rf "$OUT/run"
"$BUILD_DIR/meshlm" train --config configs/train/demo.yaml --run-dir "$OUT/run" \
  train.train_data="$OUT/prepared/train.h5" train.eval_data="$OUT/prepared/eval.h5"
# Greedy decoding: the model's most likely mesh for each point cloud.
for split in seen unseen; do
  data="$OUT/prepared/train.h5"
  [ "$split" = unseen ] && data="$OUT/prepared/eval.h5"
  rm -rf "$OUT/eval-$split"
  # Beside every generation the lookup table: the training mesh nearest its cloud.
  "$BUILD_DIR/meshlm" eval --checkpoint "$OUT/run" --data "$data" --out "$OUT/eval-$split" --samples 10000 --greedy \
    --report-samples 12 --quiet --retrieval "$OUT/prepared/train.h5"
done
echo
echo "demo: the trained model on its own training shapes (seen) and on held-out shapes (unseen):"
"$BUILD_DIR/meshlm" compare --name seen --name unseen "$OUT/eval-seen" "$OUT/eval-unseen" | tee "$OUT/eval-rows.md"
echo
echo "demo: tokenizer comparison in $OUT/report.txt, tokens in $OUT/tokens.jsonl, decoded AMT meshes in $OUT/decoded/"
echo "demo: datasets in $OUT/prepared/ (train.h5, eval.h5), preparation report $OUT/prepared/report.json"
echo "demo: training run in $OUT/run/ (metrics.jsonl, loss curve $OUT/run/loss.svg, checkpoints/)"
echo "demo: evaluations in $OUT/eval-seen/ and $OUT/eval-unseen/ (summary.md, summary.json, samples.csv, meshes/)"
echo "demo: report $OUT/eval-seen/report.html"
echo "demo: report $OUT/eval-unseen/report.html"
