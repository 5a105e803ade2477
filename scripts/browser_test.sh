#!/usr/bin/env bash
# Real-browser test of `keypose report`: writes a report and the extract JSON of the same file,
# opens the report in a headless browser and runs the checks of tests/browser/checks.mjs on it.
#   chromium (default): Debian chromium driven by playwright-core (tests/browser/chromium.mjs)
#   firefox:            Debian firefox-esr driven by puppeteer-core over WebDriver BiDi
#                       (tests/browser/firefox.mjs)
# Needs node + npm (Debian nodejs) and the browser; the only network use is `npm ci` from the npm
# registry when tests/browser/node_modules lacks a driver (it downloads no browser).
#
# With --python PACKAGE_DIR the two reports are written by the Python package instead
# (keypose.write_report, imported from PACKAGE_DIR with /usr/bin/python3) and held to the same
# checks against the CLI's `extract --json` (the dense-report checks, which need `report
# --compare`, are left out).
#
# usage: scripts/browser_test.sh [--browser chromium|firefox] [--python PACKAGE_DIR] KEYPOSE_BINARY
#        [DATA_FILE] [OUT_DIR]
# env: CHROMIUM, FIREFOX (browser binaries), KEYPOSE_DATA_DIR.
# Exit 0 pass, 1 fail; CTest treats the line "SKIP:" (exit 0) as a skip.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
usage="usage: browser_test.sh [--browser chromium|firefox] [--python PACKAGE_DIR] KEYPOSE_BINARY [DATA_FILE] [OUT_DIR]"
browser=chromium
python_package=""
while [ "${1:-}" = "--browser" ] || [ "${1:-}" = "--python" ]; do
  case "$1" in
    --browser) browser="${2:?$usage}" ;;
    --python) python_package="$(realpath "${2:?$usage}")" ;;
  esac
  shift 2
done
case "$browser" in
  chromium) binary="${CHROMIUM:-/usr/bin/chromium}"; package="Debian chromium" ;;
  firefox) binary="${FIREFOX:-/usr/bin/firefox-esr}"; package="Debian firefox-esr" ;;
  *) echo "$usage" >&2; exit 1 ;;
esac
keypose="$(realpath "${1:?$usage}")"
data="${2:-${KEYPOSE_DATA_DIR:-$here/../shared/data}/cmu/02_01.bvh}"
out="${3:-$(mktemp -d "${TMPDIR:-/tmp}/keypose-browser-XXXXXX")}"

for tool in node npm; do
  command -v "$tool" > /dev/null || { echo "SKIP: $tool not installed (Debian nodejs npm)"; exit 0; }
done
[ -x "$binary" ] || { echo "SKIP: $binary not installed ($package)"; exit 0; }
[ -f "$data" ] || { echo "SKIP: data file $data not found (set KEYPOSE_DATA_DIR)"; exit 0; }
if [ -n "$python_package" ] && ! PYTHONPATH="$python_package" /usr/bin/python3 -c "import keypose" 2> /dev/null; then
  echo "SKIP: the keypose Python package does not import from $python_package (build it first)"
  exit 0
fi
# Absolute paths: the drivers run from tests/browser.
data="$(realpath "$data")"
out="$(realpath -m "$out")"

# The report's glTF download is checked with the Khronos validator of tests/gltf (scripts/setup.sh
# installs it; npm ci here too when it is missing).
if [ ! -d "$here/tests/gltf/node_modules/gltf-validator" ]; then
  (cd "$here/tests/gltf" && npm ci --no-audit --no-fund > /dev/null)
fi
cd "$here/tests/browser"
if [ ! -d node_modules/playwright-core ] || [ ! -d node_modules/puppeteer-core ]; then
  # puppeteer-core never downloads a browser; the variable guards against a future default.
  PUPPETEER_SKIP_DOWNLOAD=1 npm ci --no-audit --no-fund > /dev/null
fi
mkdir -p "$out"
"$keypose" extract "$data" --json > "$out/extract.json"
# The same keys rebuilt by cubic Hermite: the player must show that reconstruction, and the
# report's glTF download must be the .glb extract writes for it.
"$keypose" extract "$data" --interp cubic --json --write-gltf "$out/keys-cubic.glb" > "$out/extract-cubic.json"
if [ -n "$python_package" ]; then
  PYTHONPATH="$python_package" /usr/bin/python3 - "$data" "$out" <<'PY'
import sys
import keypose
motion = keypose.read(sys.argv[1])
keypose.write_report(keypose.extract(motion), sys.argv[2] + "/report.html")
keypose.write_report(keypose.extract(motion, interp="cubic"), sys.argv[2] + "/report-cubic.html")
PY
  echo "reports written by keypose.write_report (Python package in $python_package)"
else
  "$keypose" report "$data" -o "$out/report.html"
  "$keypose" report "$data" --interp cubic -o "$out/report-cubic.html"
fi
echo "report: $out/report.html ($(wc -c < "$out/report.html") bytes)"
echo "cubic report: $out/report-cubic.html ($(wc -c < "$out/report-cubic.html") bytes)"
interp=("$out/report-cubic.html" "$out/extract-cubic.json" "$out/keys-cubic.glb")
# A report with many keys (cmu/01_06.bvh beside DATA_FILE) compared with uniform keys, the keys
# both methods give, and a narrow strip: the checks of clickable dense markers, the compared
# method's lane and text that fits. Left out (with a line saying so) when 01_06 is absent, and
# for the Python package's reports.
extra=()
dense_data="$(dirname "$data")/01_06.bvh"
if [ -n "$python_package" ]; then
  echo "note: Python reports: the dense-report checks are left out"
elif [ -f "$dense_data" ]; then
  "$keypose" extract "$dense_data" --json > "$out/dense.json"
  dense_keys="$(node -e 'console.log(JSON.parse(require("fs").readFileSync(process.argv[1])).key_count)' "$out/dense.json")"
  "$keypose" extract "$dense_data" --method uniform --keys "$dense_keys" --json > "$out/dense-uniform.json"
  "$keypose" report "$dense_data" -o "$out/dense.html" --compare uniform --compare-keys "$dense_keys"
  "$keypose" render "$data" --view front --keys 5 --height 400 -o "$out/narrow.svg" > /dev/null
  echo "dense report: $out/dense.html ($dense_keys keys, $(wc -c < "$out/dense.html") bytes)"
  extra=("$out/dense.html" "$out/dense.json" "$out/dense-uniform.json" "$out/narrow.svg")
else
  echo "note: $dense_data not found: the dense-report checks are left out"
fi
case "$browser" in
  chromium) CHROMIUM="$binary" node chromium.mjs "$out/report.html" "$out/extract.json" "$out" "${interp[@]}" "${extra[@]}" ;;
  firefox) FIREFOX="$binary" node firefox.mjs "$out/report.html" "$out/extract.json" "$out" "${interp[@]}" "${extra[@]}" ;;
esac
