#!/usr/bin/env bash
# Real-browser test of `keypose report`: writes a report and the extract JSON of the same file,
# opens the report in Debian's headless chromium through playwright-core (tests/browser) and checks
# it (tests/browser/test.mjs). Needs node + npm (Debian nodejs) and chromium; the only network use
# is `npm ci` from the npm registry when tests/browser/node_modules is missing.
#
# usage: scripts/browser_test.sh KEYPOSE_BINARY [DATA_FILE] [OUT_DIR]
# Exit 0 pass, 1 fail; CTest treats the line "SKIP:" (exit 0) as a skip.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
keypose="$(realpath "${1:?usage: browser_test.sh KEYPOSE_BINARY [DATA_FILE] [OUT_DIR]}")"
data="${2:-${KEYPOSE_DATA_DIR:-$here/../shared/data}/cmu/02_01.bvh}"
out="${3:-$(mktemp -d "${TMPDIR:-/tmp}/keypose-browser-XXXXXX")}"
chromium="${CHROMIUM:-/usr/bin/chromium}"

for tool in node npm; do
  command -v "$tool" > /dev/null || { echo "SKIP: $tool not installed (Debian nodejs npm)"; exit 0; }
done
[ -x "$chromium" ] || { echo "SKIP: $chromium not installed (Debian chromium)"; exit 0; }
[ -f "$data" ] || { echo "SKIP: data file $data not found (set KEYPOSE_DATA_DIR)"; exit 0; }

cd "$here/tests/browser"
if [ ! -d node_modules/playwright-core ]; then
  npm ci --no-audit --no-fund > /dev/null
fi
mkdir -p "$out"
"$keypose" extract "$data" --json > "$out/extract.json"
"$keypose" report "$data" -o "$out/report.html"
echo "report: $out/report.html ($(wc -c < "$out/report.html") bytes)"
CHROMIUM="$chromium" node test.mjs "$out/report.html" "$out/extract.json" "$out"
