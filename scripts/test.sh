#!/usr/bin/env bash
# Sets up and runs everything CI checks: the formatting check, the libFuzzer targets on a fixed
# number of inputs with a fixed seed (scripts/fuzz.sh --ci: about a minute each, side by side;
# KEYPOSE_FUZZ_SECONDS=N fuzzes N seconds with random seeds instead), the whole suite under
# ASan + UBSan, then clang-tidy and the whole suite in Release with warnings as errors. This is what .ci/run runs. Each stage's time is
# printed as it ends, and all of them again in one line at the end, after the Release suite's
# ctest summary.
#   KEYPOSE_QUICK=1 skips the fuzzing and sanitizer stages (for a fast local loop).
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
last=$start
stages=()
stage_done() {  # NAME: prints and records the time since the previous stage ended
  local now
  now=$(date +%s)
  stages+=("$1 $((now - last)) s")
  echo "test.sh: $1 done in $((now - last)) s ($((now - start)) s in all)"
  last=$now
}
bash scripts/setup.sh
# The tree is formatted with .clang-format (scripts/format.sh); a file that is not fails here, in seconds.
bash scripts/format.sh --check
stage_done "setup and format check"
if [ "${KEYPOSE_QUICK:-0}" != 1 ]; then
  if [ -n "${KEYPOSE_FUZZ_SECONDS:-}" ]; then bash scripts/fuzz.sh "$KEYPOSE_FUZZ_SECONDS"; else bash scripts/fuzz.sh --ci; fi
  stage_done "fuzzing"
  bash scripts/sanitize.sh
  stage_done "sanitizer build and suite"
fi
cmake --preset ci
cmake --build --preset ci -j "$(nproc)"
stage_done "release build"
# clang-tidy over the project's sources (.clang-tidy), from the build's compile_commands.json.
bash scripts/tidy.sh build/ci
stage_done "clang-tidy"
status=0
ctest --preset ci -j "$(nproc)" --timeout 600 || status=$?
stage_done "release suite"
summary=$(IFS=';'; echo "${stages[*]}")
echo "test.sh: ${summary//;/, }; total $(( $(date +%s) - start )) s"
exit "$status"
