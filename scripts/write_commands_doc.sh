#!/bin/sh
# docs/commands.md's reference part, from every subcommand's --help, so that
# the page cannot fall behind the flags: everything above the marker line is
# written by hand and kept; everything below it is regenerated. With --check
# nothing is written: exit 1 (and a diff) when the page differs from what
# the binary prints, which ctest runs (docs:commands-match-help).
#   scripts/write_commands_doc.sh [--check] [BUILD_DIR]   (default build)
set -eu
check=0
[ "${1:-}" = "--check" ] && { check=1; shift; }
bin=${1:-build}/meshlm
root=$(cd "$(dirname "$0")/.." && pwd)
page=$root/docs/commands.md
marker='<!-- Generated below by scripts/write_commands_doc.sh from each --help; edit the flags, not this part. -->'
grep -qxF "$marker" "$page" || { echo "write_commands_doc: $page has no marker line" >&2; exit 1; }
new=$(mktemp)
trap 'rm -f "$new"' EXIT
{
  sed "/^$(printf '%s' "$marker" | sed 's/[][\\/.*^$]/\\&/g')\$/q" "$page"
  # The usage lines name the binary as it was called: the page names it meshlm.
  help() { "$bin" "$@" --help | sed -E 's#^Usage: [^ ]*meshlm(-torch)?#Usage: meshlm#'; }
  echo
  echo '## meshlm'
  echo
  echo '```text'
  help
  echo '```'
  for sub in $("$bin" --help | sed -n '/^Subcommands:/,$p' | sed -n 's/^  \([a-z-]*\) .*/\1/p'); do
    echo
    echo "## meshlm $sub"
    echo
    echo '```text'
    help "$sub"
    echo '```'
  done
} > "$new"
if [ "$check" = 1 ]; then
  if ! diff -u "$page" "$new"; then
    echo "write_commands_doc: docs/commands.md differs from the --help texts: run scripts/write_commands_doc.sh" >&2
    exit 1
  fi
  echo "write_commands_doc: docs/commands.md matches every --help"
else
  cp "$new" "$page"
  echo "write_commands_doc: wrote $page"
fi
