#!/usr/bin/env bash
# Output equality check for a refactoring (issue 17): records the JSON outputs of `extract`,
# `compare` and `batch` on the real data, and later checks that another build gives the same ones.
#
#   usage: scripts/compare_outputs.sh record KEYPOSE_BINARY DIR
#          scripts/compare_outputs.sh check [--ignore KEY]... [--keep] KEYPOSE_BINARY DIR
#          scripts/compare_outputs.sh diff [--ignore KEY]... DIR OTHER_DIR
#
#   record  runs the fixed command set below with KEYPOSE_BINARY and stores every output in DIR
#           (which must be empty or absent): for each command its stdout (the JSON), its stderr
#           text and its exit code, and for each batch its whole output folder. A command the CLI
#           refuses (exit 2) is recorded like any other: exit code and message are compared too.
#   check   runs the same set into a temporary folder and compares it with DIR. Prints every
#           difference as `FILE: JSON.PATH: recorded ... | now ...` and exits 1 on any, 0 when
#           all outputs are equal. The temporary folder is removed when equal, kept (and named)
#           when not, or always with --keep.
#   diff    compares two folders that record (or check --keep) wrote, without running anything:
#           the same comparison and exit codes as check, DIR printed as "recorded", OTHER_DIR as
#           "now" (e.g. a record of the new build against the old one, with other --ignore sets).
#   --ignore KEY  (check and diff, repeatable) leaves out every JSON object key, and every
#           summary.csv column, whose name matches KEY (a shell pattern: `unit_*`), at any depth:
#           for fields that a later, intentional change adds or alters.
#
# What counts as equal: JSON is compared as values (object key order aside; numbers by value,
# so 20 == 20.0, but otherwise exactly, with no tolerance; true is not 1). Timing is left out:
# every key ending in `_ms` (timing_ms, select_ms, time_ms, batch_time_ms, ...) and the summary.csv
# column time_ms. stderr and exit codes are compared as text. summary.csv is compared cell by
# cell (numbers by value). A file present on one side only is a difference. The command list
# itself is stored (commands.txt) and compared, so a changed set is reported, not hidden. Only
# commands.txt, cases/ and batch/ of DIR are compared: RECORD_INFO (binary, date, duration) and
# notes beside them are not.
#
# The command set (all run with the data folder as `data/` in the working directory, so the
# paths inside the outputs are relative and a record can be moved or copied):
#   - every file of $DATA/manifest.tsv except the .asf skeletons: `extract FILE --json` and
#     `compare FILE --json` (default options), except compare on the longest takes (below);
#   - on cmu/02_01.bvh (the paper's walk), cmu-asf/02_01.amc (ASF/AMC, the same walk) and
#     other/dataset-1_walk_normal_001.bvh (Bandai Namco, a non-CMU skeleton): extract with
#     `--max-error 2`, `--method optimal --max-error 2`, `--angles`, `--interp slerp`,
#     `--interp cubic`, `--keys 12 --method greedy`, `--ratio 5 --method kmeans`, and every method
#     of the selector table (`keypose extract --help`) at `--keys 15`;
#   - `--method optimal --objective position --keys 10` on the short other/bvh_test1.bvh (75
#     frames) and other/dataset-1_walk_normal_001.bvh (195; the exact position objective grows
#     with the square of the frames);
#   - three refusals (exit 2): `--keys 15` on the 4 frames of other/rotation_first_root.bvh,
#     `compare --keys 5` on the 3 of other/full_precision_frame_time.bvh, an .asf as the motion;
#   - `batch data/F -o batch/F --jobs 2` for F in cmu, cmu-variants, other, cmu-asf: every result
#     JSON (and .error.json), summary.json, summary.csv.
# Left out to stay near 6 minutes on 2 cores: `compare` on the five takes of more than 3000
# frames (cmu/01_06, cmu/06_13, cmu/03_04, cmu-variants/max/94_01, other/Boxing_Toes; their
# `extract` and batch results are kept), where the O(n^2) selectors take most of the time.
# Cost: 139 commands, about 195 s of CPU; 339-423 s wall for record or check with 2 jobs on the
# 2-vCPU VM while other builds shared it (load average 6-8), so less on an idle machine.
#
# env: KEYPOSE_DATA (else KEYPOSE_DATA_DIR, else ../shared/data beside the checkout) the data
#      root; KEYPOSE_COMPARE_JOBS commands run side by side (default 2; outputs do not depend on it).
# Exit: 0 equal (check) or recorded (record), 1 differences, 2 bad usage or a setup failure.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
usage="usage: scripts/compare_outputs.sh record KEYPOSE_BINARY DIR
       scripts/compare_outputs.sh check [--ignore KEY]... [--keep] KEYPOSE_BINARY DIR
       scripts/compare_outputs.sh diff [--ignore KEY]... DIR OTHER_DIR"
die() {
  echo "compare_outputs: $*" >&2
  exit 2
}

mode="${1:-}"
case "$mode" in record | check | diff) ;; *) echo "$usage" >&2; exit 2 ;; esac
shift
ignores=()
keep=0
while [ $# -gt 0 ]; do
  case "$1" in
    --ignore) [ $# -ge 2 ] || die "--ignore needs a KEY"; ignores+=("$2"); shift 2 ;;
    --keep) keep=1; shift ;;
    --) shift; break ;;
    -*) die "unknown option $1" ;;
    *) break ;;
  esac
done
[ $# -eq 2 ] || { echo "$usage" >&2; exit 2; }
[ "$mode" != record ] || [ "${#ignores[@]}" -eq 0 ] || die "--ignore is for check and diff"
[ "$mode" = check ] || [ "$keep" -eq 0 ] || die "--keep is for check"
if [ "$mode" = diff ]; then
  kp=""
  dir="$(realpath -m "$1")"
  other="$(realpath -m "$2")"
else
  kp="$(realpath "$1")"
  dir="$(realpath -m "$2")"
  [ -x "$kp" ] || die "$1 is not an executable"
fi
data="${KEYPOSE_DATA:-${KEYPOSE_DATA_DIR:-$here/../shared/data}}"
if [ "$mode" != diff ]; then
  [ -f "$data/manifest.tsv" ] || die "no $data/manifest.tsv (set KEYPOSE_DATA)"
  data="$(realpath "$data")"
fi
jobs="${KEYPOSE_COMPARE_JOBS:-2}"

# ---- the command set: one line per command, NAME<TAB>ARGS (space-separated, no spaces inside) ----
long_takes=(cmu/01_06.bvh cmu/06_13.bvh cmu/03_04.bvh cmu-variants/max/94_01.bvh other/Boxing_Toes.bvh)
variant_files=(cmu/02_01.bvh cmu-asf/02_01.amc other/dataset-1_walk_normal_001.bvh)
methods=(cosine uniform curve kmeans tsne greedy optimal saliency afsa qpso)
command_set() {
  local f name m
  while IFS=$'\t' read -r f _; do
    [ "$f" = file ] && continue
    case "${f,,}" in *.asf) continue ;; esac
    name="${f//\//__}"
    printf 'extract/%s\textract data/%s --json\n' "$name" "$f"
    [[ " ${long_takes[*]} " == *" $f "* ]] || printf 'compare/%s\tcompare data/%s --json\n' "$name" "$f"
  done < "$data/manifest.tsv"
  for f in "${variant_files[@]}"; do
    name="${f//\//__}"
    printf 'variant/%s.max-error-2\textract data/%s --json --max-error 2\n' "$name" "$f"
    printf 'variant/%s.optimal-max-error-2\textract data/%s --json --method optimal --max-error 2\n' "$name" "$f"
    printf 'variant/%s.angles\textract data/%s --json --angles\n' "$name" "$f"
    printf 'variant/%s.slerp\textract data/%s --json --interp slerp\n' "$name" "$f"
    printf 'variant/%s.cubic\textract data/%s --json --interp cubic\n' "$name" "$f"
    printf 'variant/%s.greedy-keys-12\textract data/%s --json --keys 12 --method greedy\n' "$name" "$f"
    printf 'variant/%s.kmeans-ratio-5\textract data/%s --json --ratio 5 --method kmeans\n' "$name" "$f"
    for m in "${methods[@]}"; do
      printf 'variant/%s.%s-keys-15\textract data/%s --json --method %s --keys 15\n' "$name" "$m" "$f" "$m"
    done
  done
  for f in other/bvh_test1.bvh other/dataset-1_walk_normal_001.bvh; do
    printf 'variant/%s.optimal-position-keys-10\textract data/%s --json --method optimal --objective position --keys 10\n' \
      "${f//\//__}" "$f"
  done
  # Refusals (exit 2): their exit code and message are outputs too.
  printf 'refused/other__rotation_first_root.bvh.keys-15\textract data/other/rotation_first_root.bvh --json --keys 15\n'
  printf 'refused/other__full_precision_frame_time.bvh.compare-keys-5\tcompare data/other/full_precision_frame_time.bvh --json --keys 5\n'
  printf 'refused/cmu-asf__02.asf\textract data/cmu-asf/02.asf --json\n'
  for f in cmu cmu-variants other cmu-asf; do
    printf 'batch/%s\tbatch data/%s -o batch/%s --jobs 2\n' "$f" "$f" "$f"
  done
}

# Runs one command line of the set in the current folder (the run folder): NAME.json (stdout),
# NAME.stderr, NAME.rc under cases/ (a batch also leaves its folder batch/F).
# shellcheck disable=SC2317  # called through xargs
run_one() {
  local name="${1%%$'\t'*}" args="${1#*$'\t'}"
  local out="cases/$name"
  mkdir -p "$(dirname "$out")"
  local rc=0
  # shellcheck disable=SC2086  # ARGS is split on purpose: the set has no spaces inside arguments
  timeout 900 "$KP" $args > "$out.json" 2> "$out.stderr" < /dev/null || rc=$?
  echo "$rc" > "$out.rc"
}
export -f run_one

# Runs the whole set into the folder $1 (created, must be empty).
run_set() {
  local run="$1"
  mkdir -p "$run"
  [ -z "$(ls -A "$run")" ] || die "$run is not empty"
  ln -s "$data" "$run/data"
  command_set > "$run/commands.txt"
  # shellcheck disable=SC2016  # $1 is for the inner bash
  (cd "$run" && KP="$kp" LC_ALL=C xargs -d '\n' -P "$jobs" -I{} bash -c 'run_one "$1"' _ {} < commands.txt)
  rm "$run/data"
}

# ---- the comparer: compare_dirs RECORDED NOW [IGNORE...], exit 0 equal, 1 different ----
compare_dirs() {
  python3 - "$@" << 'PY'
import csv, fnmatch, io, json, os, sys

recorded, now = sys.argv[1], sys.argv[2]
ignores = sys.argv[3:]
diffs = 0

def report(rel, path, message):
    global diffs
    diffs += 1
    print(f"{rel}: {path}: {message}")

def ignored(key):
    return key.endswith("_ms") or any(fnmatch.fnmatchcase(key, p) for p in ignores)

def is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)

def show(v):
    s = json.dumps(v, sort_keys=True)
    return s if len(s) <= 200 else s[:200] + "..."

def compare_json(rel, path, a, b):
    if is_number(a) and is_number(b):
        if a != b:  # int against float is exact in Python: 20 == 20.0, 1 != 1.0000000000000002
            report(rel, path, f"recorded {a!r} | now {b!r}")
    elif isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if ignored(k):
                continue
            p = f"{path}.{k}"
            if k not in b:
                report(rel, p, f"only in the record ({show(a[k])})")
            elif k not in a:
                report(rel, p, f"only now ({show(b[k])})")
            else:
                compare_json(rel, p, a[k], b[k])
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            report(rel, path, f"recorded {len(a)} elements | now {len(b)}: recorded {show(a)} | now {show(b)}")
        for i, (x, y) in enumerate(zip(a, b)):
            compare_json(rel, f"{path}[{i}]", x, y)
    elif type(a) is not type(b) or a != b:
        report(rel, path, f"recorded {show(a)} | now {show(b)}")

def compare_text(rel, a, b):
    if a == b:
        return
    la, lb = a.splitlines(), b.splitlines()
    for i in range(max(len(la), len(lb))):
        x = la[i] if i < len(la) else "<none>"
        y = lb[i] if i < len(lb) else "<none>"
        if x != y:
            report(rel, f"line {i + 1}", f"recorded {x!r} | now {y!r}")
    if la == lb:
        report(rel, "bytes", "same lines, different line ends or final newline")

def as_number(s):
    try:
        return float(s)
    except ValueError:
        return None

def compare_csv(rel, a, b):
    ra, rb = list(csv.reader(io.StringIO(a))), list(csv.reader(io.StringIO(b)))
    if not ra or not rb:
        compare_text(rel, a, b)
        return
    ha, hb = ra[0], rb[0]
    ka = [c for c in ha if not ignored(c)]
    kb = [c for c in hb if not ignored(c)]
    if ka != kb:
        report(rel, "header", f"recorded columns {ka} | now {kb}")
        return
    if len(ra) != len(rb):
        report(rel, "rows", f"recorded {len(ra) - 1} rows | now {len(rb) - 1}")
    for r, (x, y) in enumerate(zip(ra[1:], rb[1:]), start=2):
        dx, dy = dict(zip(ha, x)), dict(zip(hb, y))
        for c in ka:
            u, v = dx.get(c, "<none>"), dy.get(c, "<none>")
            nu, nv = as_number(u), as_number(v)
            if (nu is not None and nv is not None and nu != nv) or ((nu is None or nv is None) and u != v):
                report(rel, f"row {r} ({dx.get('file', '?')}) column {c}", f"recorded {u!r} | now {v!r}")

def files(root):
    # The record proper; other files beside it (RECORD_INFO, notes) are not compared.
    out = {"commands.txt"} if os.path.exists(os.path.join(root, "commands.txt")) else set()
    for top in ("cases", "batch"):
        for d, _, names in os.walk(os.path.join(root, top)):
            out.update(os.path.relpath(os.path.join(d, n), root) for n in names)
    return out

def read(root, rel):
    with open(os.path.join(root, rel), encoding="utf-8", errors="surrogateescape") as f:
        return f.read()

fa, fb = files(recorded), files(now)
for rel in sorted(fa - fb):
    report(rel, "file", "only in the record")
for rel in sorted(fb - fa):
    report(rel, "file", "only now")
for rel in sorted(fa & fb):
    a, b = read(recorded, rel), read(now, rel)
    if rel.endswith(".json") and (a.strip() or b.strip()):
        try:
            ja, jb = json.loads(a), json.loads(b)
        except ValueError as e:
            compare_text(rel, a, b)
            if a != b:
                report(rel, "json", f"not comparable as JSON ({e})")
            continue
        compare_json(rel, "$", ja, jb)
    elif rel.endswith(".csv"):
        compare_csv(rel, a, b)
    else:
        compare_text(rel, a, b)
print(f"compare_outputs: {len(fa | fb)} files compared, {diffs} difference{'' if diffs == 1 else 's'}")
sys.exit(1 if diffs else 0)
PY
}

start=$(date +%s)
if [ "$mode" = record ]; then
  run_set "$dir"
  n=$(wc -l < "$dir/commands.txt")
  refused=$(grep -lvx 0 "$dir"/cases/*/*.rc 2> /dev/null | wc -l || true)
  {
    echo "recorded: $(date -u +%Y-%m-%dT%H:%M:%SZ) by scripts/compare_outputs.sh"
    echo "binary: $kp (sha256 $(sha256sum "$kp" | cut -d' ' -f1))"
    echo "script's checkout: $(git -C "$here" rev-parse HEAD 2> /dev/null || echo unknown)"
    echo "data: $data"
    echo "commands: $n, non-zero exit: $refused, seconds: $(($(date +%s) - start)), jobs: $jobs"
  } > "$dir/RECORD_INFO"
  echo "compare_outputs: recorded $n commands ($refused with a non-zero exit) into $dir in $(($(date +%s) - start)) s"
  exit 0
fi

[ -f "$dir/commands.txt" ] || die "$dir holds no record (no commands.txt)"
if [ "$mode" = diff ]; then
  [ -f "$other/commands.txt" ] || die "$other holds no record (no commands.txt)"
  rc=0
  compare_dirs "$dir" "$other" ${ignores[@]+"${ignores[@]}"} || rc=$?
  [ "$rc" -le 1 ] || die "the comparer failed (exit $rc)"
  exit "$rc"
fi
run="$(mktemp -d "${TMPDIR:-/tmp}/keypose-compare-outputs.XXXXXX")"
run_set "$run"
rc=0
compare_dirs "$dir" "$run" ${ignores[@]+"${ignores[@]}"} || rc=$?
echo "compare_outputs: check took $(($(date +%s) - start)) s"
if [ "$rc" -eq 0 ] && [ "$keep" -eq 0 ]; then
  rm -rf "$run"
else
  echo "compare_outputs: this run's outputs are in $run"
fi
[ "$rc" -eq 0 ] && echo "compare_outputs: equal to the record in $dir" && exit 0
[ "$rc" -eq 1 ] && echo "compare_outputs: DIFFERENT from the record in $dir" && exit 1
die "the comparer failed (exit $rc)"
