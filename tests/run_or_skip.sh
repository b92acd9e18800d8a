#!/bin/sh
# Runs the hidden Catch2 tests that need something outside the repository,
# or exits 77 (their ctest SKIP_RETURN_CODE) saying what is missing, so that
# ctest reports them as skipped instead of passed.
#   tests/run_or_skip.sh dir:PATH|cpu:FLAG|netns|smallfs TEST_BINARY TEST_SPEC
# smallfs: the tests run in their own mount namespace with a 64 MB tmpfs at
# $MESHLM_SMALL_FS, which they may fill.
set -u
need=$1 binary=$2 spec=$3
case "$need" in
  dir:*)
    d=${need#dir:}
    [ -d "$d" ] || { echo "skipped: $d not found"; exit 77; } ;;
  cpu:*)
    flag=${need#cpu:}
    grep -qw "$flag" /proc/cpuinfo || { echo "skipped: this CPU has no $flag (lscpu)"; exit 77; } ;;
  netns)
    probe=meshlm-probe-$$
    if ip netns add "$probe" 2> /dev/null; then
      ip netns del "$probe"
    else
      echo "skipped: cannot create network namespaces here (needs root and iproute2: ip netns add)"
      exit 77
    fi ;;
  smallfs)
    d=$(mktemp -d) || exit 2
    if ! unshare -m sh -c 'mount -t tmpfs -o size=1m meshlm-probe "$0"' "$d" 2> /dev/null; then
      rmdir "$d"
      echo "skipped: cannot mount a tmpfs here (needs root or user namespaces: unshare -m)"
      exit 77
    fi
    unshare -m sh -c 'mount -t tmpfs -o size=64m meshlm-small "$0" && MESHLM_SMALL_FS="$0" exec "$1" "$2"' "$d" "$binary" "$spec"
    status=$?
    rmdir "$d"
    exit $status ;;
  *) echo "run_or_skip.sh: unknown need '$need'" >&2; exit 2 ;;
esac
exec "$binary" "$spec"
