#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) in build-fuzz and fuzzes them. Two modes:
#   scripts/fuzz.sh [SECONDS] [TARGET...]   exploration: each target for SECONDS (default 60;
#       run longer by hand: scripts/fuzz.sh 1800), random seeds, and a corpus kept between runs
#       in a scratch folder (KEYPOSE_FUZZ_DIR, default ${TMPDIR:-/tmp}/keypose-fuzz).
#   scripts/fuzz.sh --ci [TARGET...]        what CI runs: a fixed number of inputs per target
#       (about a minute each on 2 quiet cores, the table below), a fixed seed, and a fresh corpus
#       seeded from the data, so that a run's result depends on the code alone: the run checked
#       before a commit is the run CI repeats. (Exploration with random seeds found assimp's
#       out-of-memory defects on inputs no earlier run had reached, and failed CI by chance.)
# Either way the corpus is seeded at run time from ../shared/data, never kept in the repository.
# Targets run side by side, one per core (KEYPOSE_FUZZ_PARALLEL to change). Exit status 1 if any
# target found a crash; the crash input is left in the target's folder (crash-*, timeout-*,
# oom-*) and its name printed: replay it with build-fuzz/fuzz/TARGET FILE.
#   targets: bvh_fuzz asf_amc_fuzz scene_fuzz (default all)
set -euo pipefail
cd "$(dirname "$0")/.."
ci=0
seconds=60
if [ "${1:-}" = --ci ]; then
  ci=1
  shift
elif [ -n "${1:-}" ] && [[ "$1" =~ ^[0-9]+$ ]]; then
  seconds="$1"
  shift
fi
# --ci: inputs per target (about 60 s each on this project's 2-core CI machine, measured with
# two targets side by side) and the seed.
declare -A ci_runs=([bvh_fuzz]=800000 [asf_amc_fuzz]=550000 [scene_fuzz]=25000)
ci_seed=20261224
root="$(pwd)"
data="${KEYPOSE_DATA_DIR:-$root/../shared/data}"
if ((ci)); then
  work="$(mktemp -d "${TMPDIR:-/tmp}/keypose-fuzz-ci.XXXXXX")"
else
  work="${KEYPOSE_FUZZ_DIR:-${TMPDIR:-/tmp}/keypose-fuzz}"
fi
build="${KEYPOSE_FUZZ_BUILD:-build-fuzz}"

cxx=""
for c in clang++-19 clang++-18 clang++-17 clang++-16 clang++; do
  if command -v "$c" >/dev/null; then cxx="$c"; break; fi
done
[ -n "$cxx" ] || { echo "fuzz.sh: no clang++ found (scripts/setup.sh installs clang-19)" >&2; exit 1; }

targets=("$@")
if ((${#targets[@]} == 0)); then
  for f in fuzz/*_fuzz.cpp; do targets+=("$(basename "$f" .cpp)"); done
fi

start=$(date +%s)
if [ ! -f "$build/CMakeCache.txt" ]; then
  CXX="$cxx" cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DKEYPOSE_FUZZ=ON \
    -DKEYPOSE_BUILD_TESTS=OFF -DKEYPOSE_BUILD_BENCH=OFF >/dev/null
fi
cmake --build "$build" -j "$(nproc)" --target "${targets[@]}"
echo "fuzz.sh: built ${targets[*]} in $(( $(date +%s) - start )) s"

# Seeds: every small data file whole, and every BVH cut down to its hierarchy plus two frames
# (a valid file of each skeleton that runs fast), and every AMC cut to its header plus two frames.
seed_name() { local rel="${1#"$data"/}"; echo "${rel//\//_}"; }  # cmu/02_01.bvh -> cmu_02_01.bvh
seed_bvh() {  # FILE OUTDIR
  awk 'BEGIN{m=0} { if (m==0) { print; if ($1 ~ /^MOTION/) m=1; next }
       if (m==1) { if ($1 ~ /^Frames/) { print "Frames: 2"; next }
                   if ($1 ~ /^Frame/) { print; m=2; n=0; next } }
       if (m==2 && n<2) { print; n++ } }' "$1" >"$2/$(seed_name "$1").seed"
}
seed_amc() {  # FILE OUTDIR: header lines and the first two frames (a frame starts with a number),
  # alone and after the subject's ASF and a NUL byte (the ASF\0AMC input of asf_amc_fuzz)
  local head="$2/$(seed_name "$1").seed" asf
  awk 'BEGIN{f=0} /^[0-9]+[ \t\r]*$/ {f++} { if (f<=2) print; else exit }' "$1" >"$head"
  asf="$(dirname "$1")/$(basename "$1" | sed 's/_.*//').asf"
  if [ -f "$asf" ]; then { cat "$asf"; printf '\0'; cat "$head"; } >"$head.pair"; fi
}

# Stacks with file:line (libFuzzer's reports go through the sanitizer symbolizer).
for s in llvm-symbolizer-19 llvm-symbolizer-18 llvm-symbolizer-17 llvm-symbolizer-16 llvm-symbolizer; do
  if command -v "$s" >/dev/null; then export ASAN_SYMBOLIZER_PATH="$(command -v "$s")"; break; fi
done
[ -n "${ASAN_SYMBOLIZER_PATH:-}" ] || [ ! -x /usr/lib/llvm-19/bin/llvm-symbolizer ] ||
  export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-19/bin/llvm-symbolizer
export UBSAN_OPTIONS="print_stacktrace=1:${UBSAN_OPTIONS:-}"

# Each target is one process on one core: run as many at once as there are cores (they share
# nothing but the machine), so CI's wall time is SECONDS per round of targets, not per target.
run_target() {  # TARGET: seeds it, fuzzes it for $seconds; exit 1 on a finding
  local t="$1" corpus="$work/$1/corpus" seeds="$work/$1/seeds"
  mkdir -p "$corpus" "$seeds"
  rm -f "$seeds"/*
  if [ -d "$data" ]; then
    case "$t" in
      bvh_fuzz)
        while IFS= read -r f; do seed_bvh "$f" "$seeds"; done < <(find "$data" -name '*.bvh' | sort)
        while IFS= read -r f; do cp "$f" "$seeds/$(seed_name "$f")"; done < <(find "$data" -name '*.bvh' -size -64k) ;;
      asf_amc_fuzz)
        while IFS= read -r f; do seed_amc "$f" "$seeds"; done < <(find "$data" -name '*.amc' | sort)
        while IFS= read -r f; do cp "$f" "$seeds/$(seed_name "$f")"; done < <(find "$data" -name '*.asf') ;;
      scene_fuzz)  # the format byte (0 fbx, 1 glb, 2 gltf, 3 dae, 4 x), then the file: ../shared/fbx's
        # Blender exports and the small animated assimp test models (Debian assimp-testmodels);
        # X/anim_test.x (816 KB, 800 of them its skinned cylinder's mesh) without the Mesh object:
        # its frames and the AnimationSet (16 KB), beside the small text .x models with meshes
        seed_scene() { { printf "\\$(printf '%03o' "$2")"; cat "$1"; } >"$seeds/$(basename "$1").seed"; }
        for f in "$data"/../fbx/*.fbx /usr/share/assimp/models/FBX/huesitos.fbx; do [ -f "$f" ] && seed_scene "$f" 0; done
        for f in "$data"/../fbx/02_01.glb; do [ -f "$f" ] && seed_scene "$f" 1; done
        for f in /usr/share/assimp/models/glTF2/simple_skin/simple_skin.gltf; do [ -f "$f" ] && seed_scene "$f" 2; done
        for f in /usr/share/assimp/models/Collada/box_nested_animation.dae; do [ -f "$f" ] && seed_scene "$f" 3; done
        for f in /usr/share/assimp/models/X/test_cube_text.x /usr/share/assimp/models/X/kwxport_test_cubewithvcolors.x; do
          [ -f "$f" ] && seed_scene "$f" 4
        done
        if [ -f /usr/share/assimp/models/X/anim_test.x ]; then
          awk '/^    Mesh /{skip=1} !skip{print} skip && /^    }/{skip=0}' /usr/share/assimp/models/X/anim_test.x \
            >"$work/$t/anim_test_frames.x"
          seed_scene "$work/$t/anim_test_frames.x" 4
        fi ;;
    esac
  else
    echo "fuzz.sh: $data not found, fuzzing $t without seeds" >&2
  fi
  local dict=()
  [ -f "fuzz/${t%_fuzz}.dict" ] && dict=("-dict=$root/fuzz/${t%_fuzz}.dict")
  max_len=65536
  leaks=()
  if [ "$t" = scene_fuzz ]; then
    max_len=1048576  # whole Blender exports (390 KB and more)
    # assimp 5.2.5's Collada importer leaks its partly built scene on damaged XML (found by this
    # target within a minute; a leak inside the system's libassimp, not keypose's): leaks are not
    # counted for this target, crashes, hangs and out-of-memory are.
    leaks=(-detect_leaks=0)
  fi
  local budget=(-max_total_time="$seconds")
  if ((ci)); then
    budget=(-runs="${ci_runs[$t]:-100000}" -seed="$ci_seed")
    echo "fuzz.sh: running $t on ${ci_runs[$t]:-100000} inputs, seed $ci_seed (corpus $corpus)"
  else
    echo "fuzz.sh: running $t for $seconds s (corpus $corpus)"
  fi
  if ! (cd "$work/$t" && ASAN_OPTIONS="${leaks:+detect_leaks=0:}${ASAN_OPTIONS:-}" \
        "$root/$build/fuzz/$t" "$corpus" "$seeds" "${dict[@]}" "${leaks[@]}" \
        "${budget[@]}" -max_len="$max_len" -timeout=10 -rss_limit_mb=2048 \
        -print_final_stats=1 2>"$work/$t/log.txt"); then
    echo "fuzz.sh: $t FAILED; input and stack:" >&2
    ls -1 "$work/$t"/crash-* "$work/$t"/timeout-* "$work/$t"/oom-* 2>/dev/null >&2 || true
    grep -A40 -m1 -E "ERROR|invariant broken|runtime error|deadly signal" "$work/$t/log.txt" >&2 || tail -40 "$work/$t/log.txt" >&2
    return 1
  fi
  echo "fuzz.sh: $t done: $(tail -12 "$work/$t/log.txt" | grep -E "stat::number_of_executed_units|stat::peak_rss_mb|cov:" | tail -3 | tr '\n' ' ')"
}

status=0
parallel=${KEYPOSE_FUZZ_PARALLEL:-$(nproc)}
running=0
for t in "${targets[@]}"; do
  if ((running >= parallel)); then
    wait -n || status=1
    running=$((running - 1))
  fi
  run_target "$t" &
  running=$((running + 1))
done
while ((running > 0)); do
  wait -n || status=1
  running=$((running - 1))
done
echo "fuzz.sh: total $(( $(date +%s) - start )) s"
# A CI run's folder goes unless it holds a finding.
if ((ci && status == 0)); then rm -rf "$work"; fi
exit $status
