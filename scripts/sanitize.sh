#!/usr/bin/env bash
# Builds the library, the CLI and every test with g++ AddressSanitizer + UndefinedBehaviorSanitizer
# (KEYPOSE_SANITIZE=ON) in build-asan and runs the whole test suite once. Any sanitizer report
# fails the run (-fno-sanitize-recover=all, halt_on_error). Benchmarks are not built.
# install_consumer is left out: it links an outside project against the installed library, which
# would need the sanitizer flags too and tests packaging, not memory safety.
#   usage: scripts/sanitize.sh [extra ctest arguments]
set -euo pipefail
cd "$(dirname "$0")/.."
build="${KEYPOSE_ASAN_BUILD:-build-asan}"
start=$(date +%s)
# -O1 -g1 (line tables, enough for the sanitizers' stack traces) instead of RelWithDebInfo's
# -O2 -g: instrumented -O2 with full debug info made this build 15 of CI's 27 minutes; measured
# on two files (cmd_batch.cpp, cli_extract_test.cpp) it compiles 2-3x faster this way, and the
# tests still run optimised.
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DKEYPOSE_SANITIZE=ON \
  -DKEYPOSE_BUILD_BENCH=OFF -DKEYPOSE_BUILD_TESTS=ON >/dev/null
cmake --build "$build" -j "$(nproc)"
built=$(date +%s)
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:${UBSAN_OPTIONS:-}"
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" --timeout 900 -E '^install_consumer$' "$@"
echo "sanitize.sh: build $((built - start)) s, tests $(( $(date +%s) - built )) s"
