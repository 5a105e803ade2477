#!/usr/bin/env bash
# keypose's keys against Blender's Graph Editor Decimate (docs/results.md, "Blender's Decimate"),
# both measured by keypose against the source: the cm errors and the foot slide at the source's
# contacts (bench/measure_rebuilt.cpp for Blender's export, keypose extract --json for keypose).
# Per file: keypose's cosine (alpha 0.95, N keys), greedy at N keys (linear and cubic), optimal
# under --max-error 2 (M keys), cosine and optimal with --unwrap too where the file's angles wrap;
# Decimate in ratio mode at N and at M keys per F-curve (factor 1 - K / frames), and in error mode
# at two margins (radians for the rotation curves, BVH units for the positions); first the import
# and export alone, which measures what the round trip through Blender costs by itself.
# Blender keeps the decimated action and exports it as BVH at every frame (bench/blender_decimate.py).
#   bash bench/blender_decimate.sh [build/ci] [../shared/data]
set -euo pipefail
. "$(dirname "$0")/lib.sh"
here="$(cd "$(dirname "$0")" && pwd)"
build=${1:-build/ci}
data=${2:-../shared/data}
files=(cmu/02_01.bvh cmu/09_01.bvh cmu/02_04.bvh other/dataset-1_walk_normal_001.bvh)
# Files whose Euler channels jump across +-180 degrees between frames (the Bandai walk's thighs):
# Blender's importer makes each frame's angles continuous with the last, keypose interpolates the
# file's numbers unless --unwrap, so for these the keypose rows are given with --unwrap too.
wrapping=(other/dataset-1_walk_normal_001.bvh)
tmp="$(mktemp -d "${TMPDIR:-/tmp}/keypose-decimate.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
blender_row() {  # label, source, mode, value
  local out="$tmp/decimated.bvh"
  local keys
  keys=$(blender -b --python "$here/blender_decimate.py" -- "$2" "$out" "$3" "$4" 2> /dev/null | sed -n 's/^DECIMATE //p')
  "$build/bench/measure_rebuilt" "$2" "$out" | python3 -c '
import json, sys
k = json.loads(sys.argv[3])
m = json.load(sys.stdin)
print("| {} | {} | {:.1f} per curve, {} frames keyed | {:.3f} | {:.3f} | {:.1f} | {:.1f} | {:.3f} | {:.2f} |".format(
    sys.argv[1], sys.argv[2], k["mean_keys_per_curve"], k["keyed_frames"], m["mean_cm"], m["max_cm"],
    m["source_slide_cm_per_s"], m["rebuilt_slide_cm_per_s"], m["max_contact_error_cm"],
    m["rebuilt_skating_ratio"]))' "$(basename "$2")" "$1" "$keys"
}
bench_slide_header tool
for f in "${files[@]}"; do
  path="$data/$f"
  frames=$(awk '/^Frames:/{print $2; exit}' "$path")
  n=$(bench_key_count "$build/keypose" "$path")
  m=$(bench_key_count "$build/keypose" "$path" --method optimal --max-error 2)
  blender_row "Blender import and export alone" "$path" none 0
  bench_slide_row "$build/keypose" "keypose cosine" "$path"
  bench_slide_row "$build/keypose" "keypose greedy $n keys" "$path" --method greedy --keys "$n"
  bench_slide_row "$build/keypose" "keypose greedy $n keys, cubic" "$path" --method greedy --keys "$n" --interp cubic
  bench_slide_row "$build/keypose" "keypose optimal 2 cm" "$path" --method optimal --max-error 2
  if [[ " ${wrapping[*]} " == *" $f "* ]]; then
    bench_slide_row "$build/keypose" "keypose cosine, --unwrap" "$path" --unwrap
    bench_slide_row "$build/keypose" "keypose optimal 2 cm, --unwrap" "$path" --method optimal --max-error 2 --unwrap
  fi
  for k in "$n" "$m"; do
    blender_row "Decimate ratio, $k keys a curve" "$path" ratio "$(python3 -c "print(1 - $k / $frames)")"
  done
  for margin in 0.01 0.03; do
    blender_row "Decimate error $margin" "$path" error "$margin"
  done
done
