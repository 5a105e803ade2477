#!/usr/bin/env bash
# Runs clang-tidy (checks in .clang-tidy) on the project's own sources, as compiled in a build
# folder's compile_commands.json, and exits 1 on any finding.
#   scripts/tidy.sh [BUILD_DIR] [FILE...]   (default: build/ci, else build/release)
# Without FILEs: every translation unit under $KEYPOSE_TIDY_DIRS (default "src apps": the library
# and the CLI; "src apps tests bench" adds the tests and benchmarks, not yet clean-checked).
# The build folder must have been built (or at least generated: src/render includes a header
# that the build writes). Runs $KEYPOSE_TIDY_JOBS clang-tidy processes at once (default: every
# core). CLANG_TIDY overrides the binary; the version is pinned (checks differ between versions).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
clang_tidy=${CLANG_TIDY:-clang-tidy-19}
if ! command -v "$clang_tidy" >/dev/null; then
  echo "tidy.sh: $clang_tidy not found (scripts/setup.sh installs it)" >&2
  exit 2
fi
build=${1:-}
[ $# -gt 0 ] && shift
if [ -z "$build" ]; then
  for b in build/ci build/release; do
    [ -f "$b/compile_commands.json" ] && build=$b && break
  done
fi
if [ -z "$build" ] || [ ! -f "$build/compile_commands.json" ]; then
  echo "tidy.sh: no compile_commands.json (configure first: cmake --preset ci)" >&2
  exit 2
fi
if (($#)); then
  files=("$@")
else
  # Headers are checked through the translation units that include them (HeaderFilterRegex).
  mapfile -t files < <(python3 - "$build/compile_commands.json" "$root" "${KEYPOSE_TIDY_DIRS:-src apps}" <<'PY'
import json, os, sys
root = sys.argv[2]
dirs = sys.argv[3].split()
seen = set()
for entry in json.load(open(sys.argv[1])):
    path = os.path.normpath(os.path.join(entry["directory"], entry["file"]))
    rel = os.path.relpath(path, root)
    if rel.split(os.sep)[0] in dirs and rel not in seen:
        seen.add(rel)
        print(rel)
PY
  )
fi
jobs=${KEYPOSE_TIDY_JOBS:-$(nproc)}
start=$(date +%s)
log=$(mktemp)
trap 'rm -f "$log"' EXIT
# One clang-tidy per file, $jobs at a time; each file's output is kept together.
status=0
printf '%s\n' "${files[@]}" |
  xargs -P "$jobs" -I{} sh -c 'out=$("$0" -p "$1" --quiet --extra-arg=-Wno-error "$2" 2>&1) || { printf "%s\n" "$out"; exit 1; }' \
    "$clang_tidy" "$build" {} >"$log" || status=1
grep -v -E '^[0-9]+ warnings? (and [0-9]+ errors? )?generated\.$|^Suppressed [0-9]+ warnings|^Use -header-filter|^Use -system-headers' "$log" || true
findings=$(grep -c -E '(warning|error): .*\[[a-z]' "$log" || true)
echo "tidy.sh: ${#files[@]} files, $findings findings, $(( $(date +%s) - start )) s with $jobs jobs"
exit "$status"
