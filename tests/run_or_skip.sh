#!/bin/sh
# Runs the hidden Catch2 tests that need something outside the repository,
# or exits 77 (their ctest SKIP_RETURN_CODE) saying what is missing, so that
# ctest reports them as skipped instead of passed.
#   tests/run_or_skip.sh dir:PATH|netns TEST_BINARY TEST_SPEC
set -u
need=$1 binary=$2 spec=$3
case "$need" in
  dir:*)
    d=${need#dir:}
    [ -d "$d" ] || { echo "skipped: $d not found"; exit 77; } ;;
  netns)
    probe=meshlm-probe-$$
    if ip netns add "$probe" 2> /dev/null; then
      ip netns del "$probe"
    else
      echo "skipped: cannot create network namespaces here (needs root and iproute2: ip netns add)"
      exit 77
    fi ;;
  *) echo "run_or_skip.sh: unknown need '$need'" >&2; exit 2 ;;
esac
exec "$binary" "$spec"
