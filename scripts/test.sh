#!/usr/bin/env bash
# Sets up and runs everything CI checks: the formatting check, the libFuzzer targets for 60 s
# each, the whole suite under ASan + UBSan, then clang-tidy and the whole suite in Release with
# warnings as errors (last, so that the final lines are its ctest summary). This is what .ci/run runs.
#   KEYPOSE_QUICK=1 skips the fuzzing and sanitizer stages (for a fast local loop).
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
bash scripts/setup.sh
# The tree is formatted with .clang-format (scripts/format.sh); a file that is not fails here, in seconds.
bash scripts/format.sh --check
if [ "${KEYPOSE_QUICK:-0}" != 1 ]; then
  bash scripts/fuzz.sh "${KEYPOSE_FUZZ_SECONDS:-60}"
  echo "test.sh: fuzzing done after $(( $(date +%s) - start )) s"
  bash scripts/sanitize.sh
  echo "test.sh: sanitizer suite done after $(( $(date +%s) - start )) s"
fi
cmake --preset ci
cmake --build --preset ci -j "$(nproc)"
echo "test.sh: release build done after $(( $(date +%s) - start )) s"
# clang-tidy over the project's sources (.clang-tidy), from the build's compile_commands.json.
bash scripts/tidy.sh build/ci
echo "test.sh: clang-tidy done after $(( $(date +%s) - start )) s"
ctest --preset ci -j "$(nproc)" --timeout 600
