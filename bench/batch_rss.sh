#!/usr/bin/env bash
# Peak memory (maximum resident set, /usr/bin/time) of a one-job `keypose batch` over a folder,
# as a whole process, for one or more keypose binaries run in turn, RUNS times each; prints
# min / median / max in MB (10^6 bytes). Alternating the binaries keeps them on the same machine
# state (the heap's transparent huge pages make single runs vary by ~1.5 MB).
#   bench/batch_rss.sh [-n RUNS] [-d DATA_DIR] KEYPOSE...
# e.g. bench/batch_rss.sh -n 20 /path/to/old/keypose build/release/keypose
set -euo pipefail
runs=10
data=${KEYPOSE_DATA:-$(dirname "$0")/../../shared/data}/cmu
while getopts n:d: opt; do
  case $opt in
    n) runs=$OPTARG ;;
    d) data=$OPTARG ;;
    *) exit 1 ;;
  esac
done
shift $((OPTIND - 1))
if (($# == 0)); then
  echo "usage: bench/batch_rss.sh [-n RUNS] [-d DATA_DIR] KEYPOSE..." >&2
  exit 1
fi
[ -x /usr/bin/time ] || { echo "batch_rss.sh: /usr/bin/time not found (apt-get install time)" >&2; exit 2; }
[ -d "$data" ] || { echo "batch_rss.sh: no data folder $data" >&2; exit 2; }
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
declare -A samples
for ((r = 0; r < runs; ++r)); do
  for bin in "$@"; do
    rm -rf "$scratch/out"
    /usr/bin/time -f %M -o "$scratch/rss" "$bin" batch "$data" -o "$scratch/out" --jobs 1 >/dev/null
    samples[$bin]+="$(cat "$scratch/rss") "
  done
done
for bin in "$@"; do
  # shellcheck disable=SC2086 # the samples are a space-separated list of integers
  printf '%s\n' ${samples[$bin]} | sort -n | awk -v bin="$bin" -v n="$runs" '
    { kb[NR] = $1 }
    END { med = (n % 2) ? kb[(n + 1) / 2] : (kb[n / 2] + kb[n / 2 + 1]) / 2
          printf "%s: peak RSS min %.1f, median %.1f, max %.1f MB over %d runs\n",
                 bin, kb[1] * 1.024e-3, med * 1.024e-3, kb[n] * 1.024e-3, n }'
done
