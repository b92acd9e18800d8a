#!/bin/sh
# Pictures for the docs: the 3D rows of an eval or eval-occupancy
# report.html, without its tables and captions, at thumbnail size, as a PNG.
# The report draws its meshes in a canvas, so a headless browser renders it.
#   scripts/report_picture.sh REPORT.html OUT.png [WIDTH HEIGHT]
set -eu
if [ $# -lt 2 ]; then
  echo "usage: $0 REPORT.html OUT.png [WIDTH HEIGHT]" >&2
  exit 2
fi
report=$1 out=$2 width=${3:-990} height=${4:-495}
[ -f "$report" ] || { echo "$0: no report at $report" >&2; exit 1; }
command -v chromium >/dev/null || { echo "$0: needs chromium (apt-get install chromium)" >&2; exit 1; }
compact=$(mktemp --suffix=.html)
trap 'rm -f "$compact"' EXIT
sed 's#</style>#h1,h2,p,table,.pair>div{display:none}body{margin:4px}canvas{width:150px;height:150px}.pair{margin:4px 10px}</style>#' \
  "$report" > "$compact"
chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --window-size="$width,$height" \
  --screenshot="$(realpath -m "$out")" "file://$compact" 2>/dev/null
[ -s "$out" ] || { echo "$0: chromium wrote no picture to $out" >&2; exit 1; }
echo "$out"
