#!/usr/bin/env bash
# Installs the keypose Blender add-on (blender/keypose_blender) and the keypose Python package
# where Blender finds them, and enables the add-on (docs/blender.md).
#
#   bash scripts/install-blender-addon.sh
#
# BUILD_DIR: the build folder holding the package (default build/release; built with
#   cmake --build BUILD_DIR --target keypose_python).
# BLENDER_USER_SCRIPTS: Blender's user scripts folder (default ~/.config/blender/X.Y/scripts for the
#   `blender` on PATH); the add-on goes to addons/, the package to modules/, which Blender puts on
#   sys.path (it starts without the user site, so ~/.local is not seen).
# BLENDER_USER_CONFIG: where the preferences that enable the add-on are saved (Blender's default
#   ~/.config/blender/X.Y/config unless set).
# BLENDER: the Blender executable (default blender).
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD_DIR:-build/release}
[[ $build = /* ]] || build="$root/$build"
blender=${BLENDER:-blender}

die() { echo "install-blender-addon: $*" >&2; exit 1; }

command -v "$blender" >/dev/null || die "no Blender ($blender) on PATH: install it (scripts/setup.sh)"
[[ -f $build/CMakeCache.txt ]] || die "$build is not a build folder: configure and build first, or set BUILD_DIR"
compgen -G "$build/python/keypose/_keypose*.so" >/dev/null ||
  die "$build has no Python module: cmake --build $build --target keypose_python"

version=$("$blender" --version 2>/dev/null | sed -n 's/^Blender \([0-9]*\.[0-9]*\).*/\1/p' | head -1)
[[ -n $version ]] || die "could not read the version of $blender"
scripts=${BLENDER_USER_SCRIPTS:-$HOME/.config/blender/$version/scripts}
mkdir -p "$scripts/addons" "$scripts/modules"

# The package as `cmake --install --component python` installs it, staged then moved to modules/.
stage=$(mktemp -d)
trap 'rm -rf "$stage"' EXIT
cmake --install "$build" --component python --prefix "$stage" >/dev/null
package=$(find "$stage" -type d -name keypose -path '*-packages/keypose' | head -1)
[[ -n $package ]] || die "cmake --install put no keypose package under $stage"
rm -rf "$scripts/modules/keypose" "$scripts/addons/keypose_blender"
cp -r "$package" "$scripts/modules/keypose"
cp -r "$root/blender/keypose_blender" "$scripts/addons/keypose_blender"
find "$scripts/addons/keypose_blender" -name __pycache__ -prune -exec rm -rf {} +

# Enable it and save the preferences, then check that it loads with the package.
BLENDER_USER_SCRIPTS=$scripts "$blender" -b --python-exit-code 1 --python-expr '
import bpy, addon_utils, keypose
bpy.ops.preferences.addon_enable(module="keypose_blender")
assert addon_utils.check("keypose_blender")[1], "keypose_blender did not enable"
bpy.ops.wm.save_userpref()
print("install-blender-addon: keypose", keypose.__file__)
' >"$stage/log" 2>&1 || { cat "$stage/log" >&2; die "Blender could not enable keypose_blender"; }
grep '^install-blender-addon:' "$stage/log"
echo "install-blender-addon: add-on in $scripts/addons/keypose_blender, enabled (blender -b --addons keypose_blender)"
