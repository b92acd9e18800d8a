#!/usr/bin/env bash
# Builds a corpus of real artist-made meshes from the Debian data packages in
# configs/corpus/packages.tsv: downloads the .deb files only (nothing is
# installed), extracts them (and the zip / pk3 archives inside), copies every
# file meshlm can read to OUT/meshes/<package>__<path>, each package's
# copyright file to OUT/licenses/, and writes OUT/manifest.tsv (file,
# package, licence, vertices, faces, source path, geometry hash) with
# `meshlm corpus-manifest`. A rerun reuses the downloads and extractions; a
# package that cannot be fetched is reported and skipped.
#   scripts/corpus.sh [OUT]          (make corpus; OUT defaults to corpus/)
set -euo pipefail
OUT=${1:-corpus}
BIN=${MESHLM:-build/meshlm}
LIST=${CORPUS_PACKAGES:-configs/corpus/packages.tsv}
# The extensions meshlm reads, from meshlm itself (data/io/mesh_io.cpp's list).
EXT=$("$BIN" formats --extensions | paste -sd'|')
start=$(date +%s)
mkdir -p "$OUT/debs" "$OUT/extract" "$OUT/meshes" "$OUT/licenses"
declare -A LICENSE
packages=()
while IFS=$'\t' read -r pkg license; do
  [[ -z "$pkg" || "$pkg" == \#* ]] && continue
  packages+=("$pkg")
  LICENSE[$pkg]=$license
done < "$LIST"

skipped=()
for pkg in "${packages[@]}"; do
  if ! compgen -G "$OUT/debs/${pkg}_*.deb" > /dev/null; then
    echo "corpus: downloading $pkg"
    (cd "$OUT/debs" && apt-get download "$pkg" > /dev/null 2>&1) ||
      { [ "$(id -u)" -eq 0 ] && apt-get update -qq && (cd "$OUT/debs" && apt-get download "$pkg" > /dev/null 2>&1); } ||
      { echo "corpus: cannot download $pkg: skipped" >&2; skipped+=("$pkg"); continue; }
  fi
  dir="$OUT/extract/$pkg"
  if [ ! -f "$dir/.done" ]; then
    rm -rf "$dir"
    mkdir -p "$dir"
    dpkg-deb -x "$OUT"/debs/"${pkg}"_*.deb "$dir"
    # Game data often sits in zip archives (0 A.D.'s public.zip, Quake 3 pk3s).
    find "$dir" -type f \( -iname '*.zip' -o -iname '*.pk3' \) -print0 | while IFS= read -r -d '' z; do
      unzip -qo "$z" -d "$z.unzipped" 2> /dev/null || echo "corpus: $pkg: cannot unpack $z" >&2
      rm -f "$z"
    done
    touch "$dir/.done"
  fi
  cp -f "$dir/usr/share/doc/$pkg/copyright" "$OUT/licenses/$pkg.copyright" 2> /dev/null || true
done

# Sources table: one line per readable-looking file.
sources="$OUT/sources.tsv"
: > "$sources"
for pkg in "${packages[@]}"; do
  [ -f "$OUT/extract/$pkg/.done" ] || continue
  (cd "$OUT/extract/$pkg" && find . -type f -regextype posix-extended -iregex ".*\.($EXT)" | sed 's|^\./||' | sort) |
    while IFS= read -r rel; do
      name="${pkg}__$(printf '%s' "$rel" | tr '/ ' '__')"
      cp -f "$OUT/extract/$pkg/$rel" "$OUT/meshes/$name"
      printf '%s\t%s\t%s\t%s\n' "$name" "$pkg" "${LICENSE[$pkg]}" "$rel" >> "$sources"
    done
done
"$BIN" corpus-manifest --sources "$sources" --meshes "$OUT/meshes" --out "$OUT/manifest.tsv" 2> "$OUT/left-out.txt"
echo "corpus: $(($(wc -l < "$OUT/manifest.tsv") - 1)) meshes from ${#packages[@]} packages (${#skipped[@]} skipped${skipped:+: ${skipped[*]}}) in $(($(date +%s) - start)) s; unreadable files listed in $OUT/left-out.txt"
