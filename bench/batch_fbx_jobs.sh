#!/usr/bin/env bash
# Whether `keypose batch` scales with --jobs over FBX/GLB files as it does over BVH files (issue
# 28): the shared Blender exports (../shared/fbx: .fbx and .glb) copied under COPIES names into
# one temporary folder, and as many BVH files (the shared CMU BVHs the exports were made from,
# cycled the same way) into another; hyperfine times `keypose batch DIR -o OUT --jobs 1` and
# `--jobs 2` over each (the output folder removed before every run, so nothing is skipped as
# already done), and the script prints each folder's time at --jobs 1 over its time at --jobs 2.
#   bench/batch_fbx_jobs.sh [-n COPIES] [-r RUNS] [-d SHARED_DIR] [KEYPOSE]
# e.g. bench/batch_fbx_jobs.sh -n 24 build/ci/keypose
set -euo pipefail
. "$(dirname "$0")/lib.sh"
copies=24
runs=3
shared=${KEYPOSE_SHARED:-$(dirname "$0")/../../shared}
bench_options "n=copies r=runs d=shared" "$@"
set -- "${bench_operands[@]}"
keypose=$(realpath "${1:-$(dirname "$0")/../build/ci/keypose}")
command -v hyperfine > /dev/null || bench_fail "hyperfine not found (apt-get install hyperfine)"
[ -x "$keypose" ] || bench_fail "no keypose binary $keypose"
mapfile -t scenes < <(find "$shared/fbx" -maxdepth 1 -type f \( -name '*.fbx' -o -name '*.glb' \) | sort)
((${#scenes[@]} > 0)) || bench_fail "no .fbx or .glb in $shared/fbx"
# The BVH each export was made from (../shared/fbx/README.md: NN_MM*.fbx is cmu/NN_MM.bvh).
bvhs=()
for s in "${scenes[@]}"; do
  b=$(basename "$s")
  bvhs+=("$shared/data/cmu/${b:0:5}.bvh")
done
for b in "${bvhs[@]}"; do [ -f "$b" ] || bench_fail "no $b"; done
bench_scratch
mkdir -p "$scratch/scene" "$scratch/bvh"
for ((i = 0; i < copies; ++i)); do
  s=${scenes[i % ${#scenes[@]}]}
  cp "$s" "$scratch/scene/copy$(printf %02d "$i").${s##*.}"
  cp "${bvhs[i % ${#bvhs[@]}]}" "$scratch/bvh/copy$(printf %02d "$i").bvh"
done
echo "keypose: $keypose"
echo "scene folder: $copies files cycling over: ${scenes[*]##*/}"
echo "bvh folder:   $copies files cycling over: ${bvhs[*]##*/}"
for kind in scene bvh; do
  hyperfine --style basic --runs "$runs" --warmup 1 --prepare "rm -rf '$scratch/out'" \
    --export-json "$scratch/$kind.json" \
    -n "$kind --jobs 1" "'$keypose' batch '$scratch/$kind' -o '$scratch/out' --jobs 1" \
    -n "$kind --jobs 2" "'$keypose' batch '$scratch/$kind' -o '$scratch/out' --jobs 2"
done
python3 - "$scratch" <<'EOF'
import json, sys
for kind in ("scene", "bvh"):
    r = {x["command"]: x for x in json.load(open(f"{sys.argv[1]}/{kind}.json"))["results"]}
    one, two = r[f"{kind} --jobs 1"], r[f"{kind} --jobs 2"]
    print(f"{kind}: --jobs 1 {one['mean']:.3f} s (user {one['user']:.3f} s), --jobs 2 {two['mean']:.3f} s "
          f"(user {two['user']:.3f} s): {one['mean'] / two['mean']:.2f}x faster with 2 jobs")
EOF
