#!/usr/bin/env bash
# Checks that README.md and docs/ point only at things that exist: every
# relative Markdown link (from the file's folder) and every `path` in
# backticks that starts with a top-level folder of the repository (from the
# root; globs, and stems of a .hpp/.cpp pair, allowed), and that every file
# of core/, apps/ and scripts/ is named. Prints each dangling path with its
# file and line, and each unnamed file.
#   scripts/check_docs.sh [REPO]        (make check-docs; a ctest entry)
set -uo pipefail
cd "${1:-$(dirname "$0")/..}"
shopt -s nullglob
folders='core|data|model|trainer|eval|sweep|apps|configs|tests|docs|bench|fuzz|scripts|\.ci'
files=(README.md $(find docs -name '*.md' | sort))
bad=0 checked=0
# [text](target): relative to the file's folder.
while IFS=: read -r file line target; do
  case "$target" in http://* | https://* | mailto:* | \#*) continue ;; esac
  target=${target%%#*}
  checked=$((checked + 1))
  [ -e "$(dirname "$file")/$target" ] || { echo "$file:$line: dangling link: $target"; bad=$((bad + 1)); }
done < <(grep -noE '\]\([^) ]+\)' "${files[@]}" | sed -E 's/^([^:]*):([0-9]+):\]\((.*)\)$/\1:\2:\3/')
# `folder/...`: relative to the repository root.
while IFS=: read -r file line path; do
  path=${path%%:*}  # file:line references
  checked=$((checked + 1))
  found=0
  for m in $path $path.*; do [ -e "$m" ] && found=1 && break; done
  [ "$found" -eq 1 ] || { echo "$file:$line: no such path: $path"; bad=$((bad + 1)); }
done < <(grep -noE "\`($folders)/[^\` ]*\`" "${files[@]}" | tr -d '`' | sed -E 's/[.,;)]+$//')
# Every file of core/, apps/ and scripts/ is named somewhere (by its path,
# or by the stem of a .hpp/.cpp pair): a newcomer finds what each is for.
unnamed=0
for f in core/* apps/* scripts/*; do
  [ "$(basename "$f")" = CMakeLists.txt ] && continue
  stem=${f%.*}
  grep -qF "$f" "${files[@]}" && continue
  grep -qE "${stem//./\\.}([^A-Za-z0-9_]|\$)" "${files[@]}" && continue
  echo "$f: named in no doc (docs/layout.md lists core/, apps/ and scripts/)"
  unnamed=$((unnamed + 1))
done
echo "check_docs: $checked paths and links in ${#files[@]} files, $bad dangling; $unnamed files of core/, apps/, scripts/ unnamed"
[ "$bad" -eq 0 ] && [ "$unnamed" -eq 0 ]
