#!/usr/bin/env bash
# CTest blender_addon: installs the add-on and the package from BUILD into a temporary
# BLENDER_USER_SCRIPTS (with scripts/install-blender-addon.sh, so the install is tested too), then
# runs addon_test.py in `blender -b --addons keypose_blender`. Two Blender launches besides the
# install's. Prints SKIP: without Blender or the shared data.
#   run_addon_test.sh BUILD KEYPOSE_BIN BVH POSITIONS_BVH GLB FBX...
set -euo pipefail
build=$1 keypose=$2 bvh=$3
shift 3
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
command -v blender >/dev/null || { echo "SKIP: no blender on PATH"; exit 0; }
for file in "$bvh" "$@"; do [[ -f $file ]] || { echo "SKIP: $file missing"; exit 0; }; done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export BLENDER_USER_SCRIPTS=$work/scripts BLENDER_USER_CONFIG=$work/config
BUILD_DIR=$build bash "$here/../../scripts/install-blender-addon.sh"
blender -b --addons keypose_blender --python-exit-code 1 --python "$here/addon_test.py" -- "$keypose" "$bvh" "$@" 2>&1 |
  grep -E '^(ok|FAIL|note|Error|addon test)|Traceback|Error:' || true
exit "${PIPESTATUS[0]}"
