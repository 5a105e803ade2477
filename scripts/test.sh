#!/usr/bin/env bash
# Sets up, builds with warnings as errors, and runs the whole test suite. This is what CI runs.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build/ci -G Ninja -DCMAKE_BUILD_TYPE=Release -DKEYPOSE_WERROR=ON
cmake --build build/ci -j "$(nproc)"
ctest --test-dir build/ci --output-on-failure -j "$(nproc)" --timeout 600
