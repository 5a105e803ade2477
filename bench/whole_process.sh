#!/usr/bin/env bash
# Speed as a user measures it (issue 29): whole processes, alternated, on one folder of motion
# files. A Python script that reads and extracts every file with the package's defaults
# (bench/read_extract_all.py) against `keypose batch FOLDER -o TMP --jobs 1`, each started RUNS
# times in turn (cli, python, cli, python, ...) so that a change in the machine's load hits both;
# beside the times, each process's minor page faults and peak RSS (/usr/bin/time %R %M), which do
# not depend on the load. Also the start-up of each: the same two commands on an empty folder (all
# that the program does but the files: imports, argument parsing, the summary), and the bare
# `python3 -c 'import keypose'` and `keypose --version`, so that the faults per file can be told
# from the start-up's. Faults per file are counted beyond the empty folder's (what a file adds);
# beyond the bare start-up too, as figures before 2026-12-24 were.
#
#   bench/whole_process.sh [-n RUNS] [-d DATA_DIR] [-p PYTHON] [-b BEFORE_PYTHONPATH_DIR] KEYPOSE PYTHONPATH_DIR
#   e.g. bench/whole_process.sh -n 11 build/release/keypose build/release/python
#   -b: also another build of the package (e.g. main's, /work/main/build/ci/python), the same script
#       on it in the same rounds (cli, python, python_before, ...), so that a change of the package
#       is measured before and after under the same load.
#
# Prints one line per measure: median [min-max] over the runs. The ratio is the median of the
# per-round ratios python / cli (a round runs both back to back). hyperfine is not used: it runs
# one command's runs in a block (not alternated) and reports no page faults.
set -euo pipefail
. "$(dirname "$0")/lib.sh"
runs=11
data="${KEYPOSE_DATA:-$(dirname "$0")/../../shared/data}/cmu"
python=/usr/bin/python3
before=""
bench_options "n=runs d=data p=python b=before" "$@"
bench_keypose_python "bench/whole_process.sh [-n RUNS] [-d DATA_DIR] [-p PYTHON] [-b BEFORE_PYTHONPATH_DIR] KEYPOSE PYTHONPATH_DIR" "${bench_operands[@]}"
if [ -n "$before" ]; then
  [ -d "$before/keypose" ] || bench_fail "no keypose package in $before"
  before="$(realpath "$before")"
fi
script="$(realpath "$(dirname "$0")/read_extract_all.py")"
# The package's bytecode compiled first, as an installed package has it (pip compiles on install,
# and an import writes it otherwise): with PYTHONDONTWRITEBYTECODE set in the environment, every
# run would compile __init__.py again (6 ms of each `import keypose`). The script itself is run
# as a user runs one, compiled each time.
"$python" -m compileall -q "$pypath/keypose" > /dev/null
[ -z "$before" ] || "$python" -m compileall -q "$before/keypose" > /dev/null
bench_scratch
mkdir "$scratch/empty"

# One run of a command: appends "seconds user system faults peak_kb" to $scratch/NAME.
measure() { bench_measure "$1" '%e %U %S %R %M' "${@:2}"; }

files=$(PYTHONPATH="$pypath" "$python" -c 'import sys, keypose; print(len(keypose.discover([sys.argv[1]])))' "$data")
echo "whole_process.sh: $files files under $data, $runs rounds; $(bench_load)"
for ((r = 0; r < runs; ++r)); do
  rm -rf "$scratch/out"
  measure cli "$kp" batch "$data" -o "$scratch/out" --jobs 1
  PYTHONPATH="$pypath" measure python "$python" "$script" "$data"
  [ -z "$before" ] || PYTHONPATH="$before" measure python_before "$python" "$script" "$data"
  rm -rf "$scratch/out"
  measure cli_empty "$kp" batch "$scratch/empty" -o "$scratch/out" --jobs 1
  PYTHONPATH="$pypath" measure python_empty "$python" "$script" "$scratch/empty"
  measure cli_start "$kp" --version
  PYTHONPATH="$pypath" measure python_start "$python" -c 'import keypose'
  [ -z "$before" ] || PYTHONPATH="$before" measure python_before_start "$python" -c 'import keypose'
done
echo "whole_process.sh: load average at the end $(cut -d' ' -f1-3 /proc/loadavg)"

names="cli python cli_empty python_empty cli_start python_start"
[ -z "$before" ] || names="$names python_before python_before_start"
for name in $names; do
  printf '%-19s wall %s s, CPU user %s s + system %s s, minor faults %s, peak RSS %s KB\n' "$name" \
    "$(bench_stat "$name" 1)" "$(bench_stat "$name" 2)" "$(bench_stat "$name" 3)" "$(bench_stat "$name" 4)" "$(bench_stat "$name" 5)"
done
paste -d' ' "$scratch/cli" "$scratch/python" | awk '{ print $6 / $1, ($7 + $8) / ($2 + $3) }' > "$scratch/ratio"
printf 'python / cli  wall %s, CPU %s (per round, median [min-max])\n' "$(bench_stat ratio 1)" "$(bench_stat ratio 2)"
if [ -n "$before" ]; then
  paste -d' ' "$scratch/cli" "$scratch/python_before" | awk '{ print $6 / $1, ($7 + $8) / ($2 + $3) }' > "$scratch/ratio_before"
  printf 'python_before / cli  wall %s, CPU %s (per round, median [min-max])\n' "$(bench_stat ratio_before 1)" "$(bench_stat ratio_before 2)"
fi
# Faults per file: the median run's faults less the median start-up's, over the files.
per_file() {
  awk -v c="$(bench_median cli 4)" -v cs="$(bench_median "cli_$1" 4)" -v p="$(bench_median python 4)" -v ps="$(bench_median "python_$1" 4)" -v n="$files" -v what="$2" \
    'BEGIN { printf "faults per file beyond %s: cli %.1f, python %.1f (python / cli %.2f)\n", what, (c - cs) / n, (p - ps) / n, ((c - cs) > 0 ? (p - ps) / (c - cs) : 0) }'
}
per_file empty "the same command on an empty folder"
per_file start "import keypose / keypose --version"
