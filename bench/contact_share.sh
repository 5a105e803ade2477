#!/usr/bin/env bash
# Contact detection's share of an extract as a user meets it (issue 27's target: detection under
# 5 % of an extract; docs/results.md, "Foot sliding", the share as users measure it). Per file
# (cmu/02_01.bvh, cmu/01_06.bvh) and per round, one after the other:
#   - the whole `keypose extract FILE` process (text output, the command's defaults), hyperfine -N
#     with 5 warm-up runs and RUNS timed runs: its mean wall time and standard deviation, and its
#     CPU time (user + system);
#   - build/.../bench/contacts_bench's BM_ContactShareFile: extract_file (the library's file-level
#     call, which the CLI and Python's keypose.extract(path) run) and then detect_contacts alone on
#     the frames it analysed, in the same iterations; detect_ms / the process's wall time and
#     detect_cpu_ms / its CPU time are detection's share of the whole process, detect_pct and
#     detect_cpu_pct its share of extract_file;
#   - contacts_bench's BM_ContactShare: the same for extract_keys alone on pre-analysed frames
#     (the in-process figure of before);
#   - the start-up alone, `keypose --version` by hyperfine the same way, once per round: what the
#     process costs before it reads a file;
#   - `keypose extract FILE --json` once: its timing_ms.contacts (detection and foot slide, in a
#     fresh process as the process itself clocks it) / hyperfine's mean wall time of the process.
# The benchmarks run with glibc's trimming and mapping off (GLIBC_TUNABLES below, as the figures
# before: without it extract_keys swings with page faults); the CLI runs as users run it.
# Prints one line per measure and file: median [min-max] over the rounds, and the machine's load.
#
#   bash bench/contact_share.sh [-n ROUNDS] [-r RUNS] [-d DATA_DIR] BUILD
#   e.g. bash bench/contact_share.sh -n 5 -r 30 build/ci
set -euo pipefail
. "$(dirname "$0")/lib.sh"
rounds=5
runs=30
data="$(dirname "$0")/../../shared/data"
bench_options "n=rounds r=runs d=data" "$@"
if ((${#bench_operands[@]} != 1)); then
  echo "usage: bash bench/contact_share.sh [-n ROUNDS] [-r RUNS] [-d DATA_DIR] BUILD" >&2
  exit 1
fi
build=${bench_operands[0]}
command -v hyperfine > /dev/null || bench_fail "hyperfine not found (apt-get install hyperfine)"
kp="$(realpath "$build/keypose")"
bench="$(realpath "$build/bench/contacts_bench")"
if [ ! -x "$kp" ] || [ ! -x "$bench" ]; then bench_fail "$build/keypose or $build/bench/contacts_bench not built"; fi
[ -d "$data/cmu" ] || bench_fail "no data folder $data/cmu"
data="$(realpath "$data")"
tunables=glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=1073741824
files=(02_01.bvh 01_06.bvh)  # contacts_bench's kFiles, in its order (the benchmarks' argument)
bench_scratch

echo "contact_share.sh: $rounds rounds, hyperfine $runs runs each; $(bench_load)"
for ((r = 0; r < rounds; ++r)); do
  hyperfine -N --style none --warmup 5 --runs "$runs" --export-json "$scratch/hf.json" "$kp --version" > /dev/null
  python3 -c 'import json, sys; print("%.4g" % (1000 * json.load(open(sys.argv[1]))["results"][0]["mean"]))' \
    "$scratch/hf.json" >> "$scratch/startup"
  for i in "${!files[@]}"; do
    f="$data/cmu/${files[$i]}"
    hyperfine -N --style none --warmup 5 --runs "$runs" --export-json "$scratch/hf.json" "$kp extract $f" > /dev/null
    GLIBC_TUNABLES=$tunables KEYPOSE_DATA_DIR="$data" "$bench" --benchmark_format=json \
      --benchmark_filter="^BM_ContactShare(File)?/$i\$" > "$scratch/bm.json" 2> /dev/null
    "$kp" extract "$f" --json > "$scratch/extract.json"
    python3 - "$scratch" "$i" << 'EOF'
import json, sys
scratch, i = sys.argv[1], sys.argv[2]
hf = json.load(open(f"{scratch}/hf.json"))["results"][0]
bm = {b["name"]: b for b in json.load(open(f"{scratch}/bm.json"))["benchmarks"]}
file_bm, keys_bm = bm[f"BM_ContactShareFile/{i}"], bm[f"BM_ContactShare/{i}"]
t = json.load(open(f"{scratch}/extract.json"))["timing_ms"]
process_ms = 1000 * hf["mean"]
process_cpu_ms = 1000 * (hf["user"] + hf["system"])
row = [process_ms, 1000 * hf["stddev"], process_cpu_ms, file_bm["detect_ms"], file_bm["detect_cpu_ms"],
       100 * file_bm["detect_ms"] / process_ms, 100 * file_bm["detect_cpu_ms"] / process_cpu_ms, t["contacts"],
       100 * t["contacts"] / process_ms, file_bm["file_ms"], file_bm["detect_pct"], file_bm["detect_cpu_pct"],
       keys_bm["detect_pct"], keys_bm["detect_cpu_pct"]]
with open(f"{scratch}/rows{i}", "a") as out:
    out.write(" ".join(f"{v:.4g}" for v in row) + "\n")
EOF
  done
done
echo "keypose --version, whole process, wall ms (hyperfine mean):       $(bench_stat startup 1)"
for i in "${!files[@]}"; do
  cp "$scratch/rows$i" "$scratch/r"
  echo "${files[$i]}:"
  echo "  keypose extract FILE, whole process, wall ms (hyperfine mean):  $(bench_stat r 1) (sd $(bench_stat r 2))"
  echo "  the same, CPU ms (hyperfine user + system):                      $(bench_stat r 3)"
  echo "  detect_contacts alone, wall ms (BM_ContactShareFile detect_ms):  $(bench_stat r 4)"
  echo "  detect_contacts alone, CPU ms (detect_cpu_ms):                   $(bench_stat r 5)"
  echo "  detection / the whole process, % wall:                           $(bench_stat r 6)"
  echo "  detection / the whole process, % CPU:                            $(bench_stat r 7)"
  echo "  the process's contacts stage, ms (--json timing_ms.contacts):    $(bench_stat r 8)"
  echo "  that stage / the whole process, % wall:                          $(bench_stat r 9)"
  echo "  extract_file, wall ms (BM_ContactShareFile file_ms):             $(bench_stat r 10)"
  echo "  detection / extract_file, % wall:                                $(bench_stat r 11)"
  echo "  detection / extract_file, % CPU:                                 $(bench_stat r 12)"
  echo "  detection / extract_keys on pre-analysed frames, % wall:         $(bench_stat r 13)"
  echo "  detection / extract_keys on pre-analysed frames, % CPU:          $(bench_stat r 14)"
done
echo "load at the end: $(bench_load)"
