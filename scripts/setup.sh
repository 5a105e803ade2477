#!/usr/bin/env bash
# Installs every Debian package keypose needs to build, test, benchmark and fuzz. Idempotent.
set -euo pipefail
packages=(
  cmake ninja-build g++ pkg-config git
  libfmt-dev nlohmann-json3-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libassimp-dev zlib1g-dev assimp-utils assimp-testmodels   # FBX/glTF/Collada input (library), test oracle, test models
  librsvg2-bin                                   # SVG -> PNG for `keypose render --png`
  chromium nodejs                                # browser test of `keypose report` (npm: bundled with
                                                 # nodesource nodejs; with Debian nodejs add npm)
  firefox-esr                                    # the same browser test in Firefox (WebDriver BiDi)
  clang-14 libclang-rt-14-dev                     # libFuzzer + sanitizers
  clang-19 libclang-rt-19-dev                     # fuzz/: clang 14 cannot compile libstdc++ 12 <expected>
  clang-format-19 clang-tidy-19                   # scripts/format.sh, scripts/tidy.sh (pinned: versions differ)
  hyperfine python3
  blender                                       # tests/cli/cli_gltf_clients_test.cpp: Blender 3.4 imports glTF and BVH
  pybind11-dev python3-dev python3-numpy python3-pytest   # the Python module (python/, docs/python.md)
  python3-distributed                            # keypose.dask and its LocalCluster test
  slurm-wlm munge                                # the Slurm job-array test (scripts/slurm-batch.sh)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO=sudo
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi
# Debian's nodejs comes without npm (NodeSource's bundles it): the browser test needs npm.
if ! command -v npm >/dev/null; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO=sudo
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends npm
fi
# The glTF clients under Node (tests/gltf: Khronos gltf-validator, three.js), pinned by its
# package-lock.json.
if [ ! -d "$(dirname "$0")/../tests/gltf/node_modules/three" ] || [ ! -d "$(dirname "$0")/../tests/gltf/node_modules/gltf-validator" ]; then
  (cd "$(dirname "$0")/../tests/gltf" && npm ci --no-audit --no-fund)
fi
