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
#   bench/whole_process.sh [-n RUNS] [-d DATA_DIR] [-p PYTHON] KEYPOSE PYTHONPATH_DIR
#   e.g. bench/whole_process.sh -n 11 build/release/keypose build/release/python
#
# Prints one line per measure: median [min-max] over the runs. The ratio is the median of the
# per-round ratios python / cli (a round runs both back to back). hyperfine is not used: it runs
# one command's runs in a block (not alternated) and reports no page faults.
set -euo pipefail
runs=11
data="${KEYPOSE_DATA:-$(dirname "$0")/../../shared/data}/cmu"
python=/usr/bin/python3
while getopts n:d:p: opt; do
  case $opt in
    n) runs=$OPTARG ;;
    d) data=$OPTARG ;;
    p) python=$OPTARG ;;
    *) exit 1 ;;
  esac
done
shift $((OPTIND - 1))
if (($# != 2)); then
  echo "usage: bench/whole_process.sh [-n RUNS] [-d DATA_DIR] [-p PYTHON] KEYPOSE PYTHONPATH_DIR" >&2
  exit 1
fi
[ -x /usr/bin/time ] || { echo "whole_process.sh: /usr/bin/time not found (apt-get install time)" >&2; exit 2; }
[ -d "$data" ] || { echo "whole_process.sh: no data folder $data" >&2; exit 2; }
kp="$(realpath "$1")"
pypath="$(realpath "$2")"
script="$(realpath "$(dirname "$0")/read_extract_all.py")"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
mkdir "$scratch/empty"

# One run of a command: appends "seconds user system faults peak_kb" to $scratch/NAME.
measure() {
  local name=$1
  shift
  /usr/bin/time -f '%e %U %S %R %M' -o "$scratch/one" "$@" > /dev/null 2> "$scratch/stderr" || {
    echo "whole_process.sh: $name failed:" >&2
    cat "$scratch/stderr" >&2
    exit 2
  }
  cat "$scratch/one" >> "$scratch/$name"
}

files=$(PYTHONPATH="$pypath" "$python" -c 'import sys, keypose; print(len(keypose.discover([sys.argv[1]])))' "$data")
echo "whole_process.sh: $files files under $data, $runs rounds; $(nproc) CPUs, load average $(cut -d' ' -f1-3 /proc/loadavg)"
for ((r = 0; r < runs; ++r)); do
  rm -rf "$scratch/out"
  measure cli "$kp" batch "$data" -o "$scratch/out" --jobs 1
  PYTHONPATH="$pypath" measure python "$python" "$script" "$data"
  rm -rf "$scratch/out"
  measure cli_empty "$kp" batch "$scratch/empty" -o "$scratch/out" --jobs 1
  PYTHONPATH="$pypath" measure python_empty "$python" "$script" "$scratch/empty"
  measure cli_start "$kp" --version
  PYTHONPATH="$pypath" measure python_start "$python" -c 'import keypose'
done
echo "whole_process.sh: load average at the end $(cut -d' ' -f1-3 /proc/loadavg)"

# column COL of file NAME: "median [min-max]"
stat_of() {
  sort -g <(cut -d' ' -f"$2" "$scratch/$1") | awk '{ v[NR] = $1 } END {
    m = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
    printf "%g [%g-%g]", m, v[1], v[NR] }'
}
for name in cli python cli_empty python_empty cli_start python_start; do
  printf '%-13s wall %s s, CPU user %s s + system %s s, minor faults %s, peak RSS %s KB\n' "$name" \
    "$(stat_of "$name" 1)" "$(stat_of "$name" 2)" "$(stat_of "$name" 3)" "$(stat_of "$name" 4)" "$(stat_of "$name" 5)"
done
paste -d' ' "$scratch/cli" "$scratch/python" | awk '{ print $6 / $1, ($7 + $8) / ($2 + $3) }' > "$scratch/ratio"
printf 'python / cli  wall %s, CPU %s (per round, median [min-max])\n' "$(stat_of ratio 1)" "$(stat_of ratio 2)"
# Faults per file: the median run's faults less the median start-up's, over the files.
med() { cut -d' ' -f"$2" "$scratch/$1" | sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
per_file() {
  awk -v c="$(med cli 4)" -v cs="$(med "cli_$1" 4)" -v p="$(med python 4)" -v ps="$(med "python_$1" 4)" -v n="$files" -v what="$2" \
    'BEGIN { printf "faults per file beyond %s: cli %.1f, python %.1f (python / cli %.2f)\n", what, (c - cs) / n, (p - ps) / n, ((c - cs) > 0 ? (p - ps) / (c - cs) : 0) }'
}
per_file empty "the same command on an empty folder"
per_file start "import keypose / keypose --version"
