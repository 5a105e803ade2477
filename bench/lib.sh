# What the benchmark scripts of bench/ share; sourced (`. "$(dirname "$0")/lib.sh"`), never run.
# Each function names the script that sourced it in its messages ($bench_name).

bench_name=$(basename "$0")

# bench_options SPEC "$@": the script's options, SPEC a list of LETTER=VARIABLE ("n=runs d=data"):
# `-n VALUE` sets runs. The operands after the options are left in the array bench_operands. An
# unknown option or one without its value: getopts' message, and exit 1 (a usage error).
bench_options() {
  local spec=$1 optstring="" pair opt OPTIND=1
  shift
  for pair in $spec; do optstring+="${pair%%=*}:"; done
  while getopts "$optstring" opt; do
    [ "$opt" != "?" ] || exit 1
    for pair in $spec; do
      if [ "$opt" = "${pair%%=*}" ]; then printf -v "${pair#*=}" '%s' "$OPTARG"; fi
    done
  done
  bench_operands=("${@:OPTIND}")
}

# bench_keypose_python USAGE OPERAND...: the operands KEYPOSE PYTHONPATH_DIR of the whole-process
# benchmarks (else "usage: USAGE", exit 1), with /usr/bin/time and the folder $data there (else
# exit 2); sets kp and pypath to their absolute paths.
bench_keypose_python() {
  local usage=$1
  shift
  if (($# != 2)); then
    echo "usage: $usage" >&2
    exit 1
  fi
  bench_need_time
  [ -d "$data" ] || bench_fail "no data folder $data"
  kp="$(realpath "$1")"
  pypath="$(realpath "$2")"
}

# bench_fail MESSAGE: the script's name and MESSAGE on stderr, exit 2 (a missing tool or input).
bench_fail() {
  echo "$bench_name: $*" >&2
  exit 2
}

# bench_need_time: /usr/bin/time (GNU time, for page faults and peak RSS) or exit 2.
bench_need_time() {
  [ -x /usr/bin/time ] || bench_fail "/usr/bin/time not found (apt-get install time)"
}

# bench_scratch: a temporary folder in $scratch, removed when the script exits.
bench_scratch() {
  scratch=$(mktemp -d)
  trap 'rm -rf "$scratch"' EXIT
}

# bench_measure NAME FORMAT CMD...: runs CMD under /usr/bin/time -f FORMAT and appends its line to
# $scratch/NAME (CMD's output in $scratch/stdout and $scratch/stderr); a failed CMD ends the script
# with the end of its stderr (exit 2).
bench_measure() {
  local name=$1 format=$2
  shift 2
  /usr/bin/time -f "$format" -o "$scratch/one" "$@" > "$scratch/stdout" 2> "$scratch/stderr" || {
    echo "$bench_name: $name failed:" >&2
    tail -n 20 "$scratch/stderr" >&2
    exit 2
  }
  cat "$scratch/one" >> "$scratch/$name"
}

# bench_stat NAME COL: column COL of $scratch/NAME as "median [min-max]".
bench_stat() {
  sort -g <(cut -d' ' -f"$2" "$scratch/$1") | awk '{ v[NR] = $1 } END {
    m = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
    printf "%g [%g-%g]", m, v[1], v[NR] }'
}

# bench_median NAME COL: the median alone.
bench_median() { bench_stat "$1" "$2" | cut -d' ' -f1; }

# bench_load: "N CPUs, load average A B C" (printed beside every measurement: times depend on it).
bench_load() { echo "$(nproc) CPUs, load average $(cut -d' ' -f1-3 /proc/loadavg)"; }

# The foot slide tables (docs/results.md, "Foot sliding", "Blender's Decimate"): the header, and
# bench_slide_row KEYPOSE LABEL FILE [extract arguments]: one row of `keypose extract FILE --json`
# (keys, mean and max cm, the source's and the rebuilt slide, the largest contact error, the
# skating ratio). TOOL is the second column's title.
bench_slide_header() {
  echo "| file | $1 | keys | mean cm | max cm | source slide cm/s | rebuilt slide cm/s | max contact cm | skating ratio |"
  echo "|---|---|---|---|---|---|---|---|---|"
}
bench_slide_row() {
  local keypose=$1 label=$2
  shift 2
  "$keypose" extract "$@" --json | python3 -c '
import json, sys
j = json.load(sys.stdin)
e = j["error"]
s = e["foot_slide"]
print("| {} | {} | {} | {:.3f} | {:.3f} | {:.1f} | {:.1f} | {:.3f} | {:.2f} |".format(
    sys.argv[1], sys.argv[2], j["key_count"], e["position_mean_cm"], e["position_max_cm"],
    s["source_cm_per_s"], s["reconstruction_cm_per_s"], s["max_contact_error_cm"],
    s["reconstruction_skating_ratio"]))' "$(basename "$1")" "$label"
}

# bench_key_count KEYPOSE FILE [extract arguments]: the key count of that extraction.
bench_key_count() {
  local keypose=$1
  shift
  "$keypose" extract "$@" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["key_count"])'
}
