#!/usr/bin/env bash
# Peak memory (maximum resident set, /usr/bin/time) and minor page faults of `keypose batch` over
# a folder (one job unless -j), as a whole process, for one or more keypose binaries run in turn,
# RUNS times each; prints min / median / max in MB (10^6 bytes) and of the faults. Alternating the
# binaries keeps them on the same machine state (the heap's transparent huge pages make single
# runs vary by ~1.5 MB). Batch options after `--` go to every run (a promise batch, say).
#   bench/batch_rss.sh [-n RUNS] [-d DATA_DIR] [-j JOBS] KEYPOSE... [-- BATCH_OPTION...]
# e.g. bench/batch_rss.sh -n 20 /path/to/old/keypose build/release/keypose
#      bench/batch_rss.sh -n 5 -j 1 old/keypose build/ci/keypose -- --method greedy --max-error 2 --joint-error '*Hand*=1'
set -euo pipefail
runs=10
jobs=1
data=${KEYPOSE_DATA:-$(dirname "$0")/../../shared/data}/cmu
while getopts n:d:j: opt; do
  case $opt in
    n) runs=$OPTARG ;;
    d) data=$OPTARG ;;
    j) jobs=$OPTARG ;;
    *) exit 1 ;;
  esac
done
shift $((OPTIND - 1))
bins=()
while (($# > 0)) && [ "$1" != -- ]; do
  bins+=("$1")
  shift
done
(($# > 0)) && shift  # the --
extra=("$@")
if ((${#bins[@]} == 0)); then
  echo "usage: bench/batch_rss.sh [-n RUNS] [-d DATA_DIR] [-j JOBS] KEYPOSE... [-- BATCH_OPTION...]" >&2
  exit 1
fi
[ -x /usr/bin/time ] || { echo "batch_rss.sh: /usr/bin/time not found (apt-get install time)" >&2; exit 2; }
[ -d "$data" ] || { echo "batch_rss.sh: no data folder $data" >&2; exit 2; }
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
declare -A samples faults
for ((r = 0; r < runs; ++r)); do
  for bin in "${bins[@]}"; do
    rm -rf "$scratch/out"
    /usr/bin/time -f '%M %R' -o "$scratch/rss" "$bin" batch "$data" -o "$scratch/out" --jobs "$jobs" \
      "${extra[@]}" >/dev/null
    read -r kb minor < "$scratch/rss"
    samples[$bin]+="$kb "
    faults[$bin]+="$minor "
  done
done
stats() {  # stats SCALE: min, median, max of the integers on stdin, times SCALE
  sort -n | awk -v s="$1" '{ v[NR] = $1 }
    END { med = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
          printf "min %.1f, median %.1f, max %.1f", v[1] * s, med * s, v[NR] * s }'
}
echo "batch_rss.sh: $data, --jobs $jobs ${extra[*]}, $runs runs; load average $(cut -d' ' -f1-3 /proc/loadavg)"
for bin in "${bins[@]}"; do
  # shellcheck disable=SC2086 # the samples are space-separated lists of integers
  echo "$bin: peak RSS $(printf '%s\n' ${samples[$bin]} | stats 1.024e-3) MB;" \
    "minor faults $(printf '%s\n' ${faults[$bin]} | stats 1)"
done
