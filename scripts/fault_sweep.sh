#!/usr/bin/env bash
# Fault sweep of the keypose executable (issue 16): what damaged files, a killed batch and failing
# outputs do. Three parts, each prints its tally; the exit status is 1 when any check fails.
#   usage: scripts/fault_sweep.sh KEYPOSE [DATA_DIR] [RUNS]
#     KEYPOSE   the executable (build/release/keypose)
#     DATA_DIR  the real data (default ../shared/data); copies are made in a scratch folder
#     RUNS      damaged-file runs (default 600; 0 skips part 1)
#
# 1. Damaged files: RUNS runs of `info` and `extract` on copies of data files cut short or with
#    1-4 bytes changed (seeded, so a failure names a reproducible variant). Each must exit 0 or 2
#    within 30 s, never by a signal, and on 2 print exactly one line, "keypose: error: ...".
# 2. SIGKILL during batch: a batch over copies of the CMU files is killed (kill -9) at 12 moments.
#    After each kill every result NAME.json there is complete JSON (or absent); a rerun then
#    finishes, and its summary and results equal those of one uninterrupted run (times aside).
# 3. Output faults: /dev/full is exit 3; a folder where no file can be created is exit 3; an
#    output that is a symlink is written through (the link stays); -o /dev/null leaves /dev/null a
#    character device; a FIFO named .bvh as input is exit 2 at once.
# Not a ctest test: part 2 depends on timing (where the kills land), which tests must not.
set -uo pipefail
kp="$(realpath "${1:?usage: scripts/fault_sweep.sh KEYPOSE [DATA_DIR] [RUNS]}")"
data="$(realpath "${2:-$(dirname "$0")/../../shared/data}")"
runs="${3:-600}"
work="$(mktemp -d "${TMPDIR:-/tmp}/keypose-fault-sweep.XXXXXX")"
trap 'rm -rf "$work"' EXIT
failures=0
fail() {
  echo "FAIL: $*" >&2
  failures=$((failures + 1))
}

# ---- 1. damaged files ----
mkdir -p "$work/damaged"
sources=("$data"/cmu/02_01.bvh "$data"/cmu/02_02.bvh "$data"/other/*.bvh)
cp "$data/cmu-asf/35.asf" "$work/damaged/35.asf" 2>/dev/null && sources+=("$data/cmu-asf/35_01.amc")
RANDOM=16
ok=0
bad_input=0
for ((i = 0; i < runs / 2; ++i)); do
  src="${sources[$((i % ${#sources[@]}))]}"
  ext="${src##*.}"
  # AMC variants sit beside the ASF copy, under the subject's name, so that it is found.
  v="$work/damaged/35_v$i.$ext"
  [ "$ext" = amc ] || v="$work/damaged/v$i.$ext"
  size=$(stat -c %s "$src")
  if ((i % 2 == 0)); then
    what="cut at"
    at=$(((RANDOM * 32768 + RANDOM) % size))
    head -c "$at" "$src" >"$v"
  else
    what="bytes changed from"
    cp "$src" "$v"
    # Mostly in the first 4 KiB, where the structure is parsed.
    range=$((i % 4 == 1 ? (size < 4096 ? size : 4096) : size))
    at=$(((RANDOM * 32768 + RANDOM) % range))
    for ((k = 0; k < 1 + RANDOM % 4; ++k)); do
      pos=$(((at + RANDOM % 64) % size))
      printf "\\x$(printf %02x $((RANDOM % 256)))" | dd of="$v" bs=1 seek="$pos" count=1 conv=notrunc status=none
    done
  fi
  for cmd in info extract; do
    timeout 30 "$kp" "$cmd" "$v" >/dev/null 2>"$work/err"
    rc=$?
    label="$cmd $(basename "$src") $what $at (variant $i)"
    case $rc in
      0) ok=$((ok + 1)) ;;
      2)
        bad_input=$((bad_input + 1))
        [ "$(wc -l <"$work/err")" -eq 1 ] || fail "$label: error is not one line: $(head -c 300 "$work/err")"
        grep -q '^keypose: error: ' "$work/err" || fail "$label: error without 'keypose: error: '"
        ;;
      124) fail "$label: no answer within 30 s" ;;
      *) fail "$label: exit $rc $(head -c 300 "$work/err")" ;;
    esac
  done
  rm -f "$v"
done
echo "damaged files: $((ok + bad_input)) runs: $ok read, $bad_input located errors (exit 2), $failures failures"

# ---- 2. SIGKILL during batch ----
before=$failures
mkdir -p "$work/in"
cp "$data"/cmu/*.bvh "$work/in/"
"$kp" batch "$work/in" -o "$work/ref" -j 2 >/dev/null 2>&1 || fail "reference batch failed"
strip() { jq -S 'del(.. | .time_ms?, .batch_time_ms?, .timing_ms?)' "$1"; }
kills=0
for delay in 0.02 0.05 0.1 0.15 0.2 0.3 0.4 0.5 0.6 0.7 0.85 1; do
  rm -rf "$work/out"
  "$kp" batch "$work/in" -o "$work/out" -j 2 >/dev/null 2>&1 &
  pid=$!
  sleep "$delay"
  kill -9 "$pid" 2>/dev/null && kills=$((kills + 1))
  wait "$pid" 2>/dev/null
  complete=0
  while IFS= read -r -d '' f; do
    if jq -e . "$f" >/dev/null 2>&1; then complete=$((complete + 1)); else fail "killed at ${delay}s: $f is not complete JSON"; fi
  done < <(find "$work/out" -name '[!.]*.json' -print0 2>/dev/null)
  "$kp" batch "$work/in" -o "$work/out" -j 2 >/dev/null 2>&1 || fail "rerun after the kill at ${delay}s failed"
  diff <(strip "$work/ref/summary.json" | jq 'del(.skipped, .ok, .results[].status)') \
       <(strip "$work/out/summary.json" | jq 'del(.skipped, .ok, .results[].status)') >/dev/null ||
    fail "killed at ${delay}s: the rerun's summary differs from one run's"
  compared=0
  while IFS= read -r -d '' r; do
    rel="${r#"$work/ref/"}"
    [ -f "$work/out/$rel" ] || { fail "killed at ${delay}s: no $rel after the rerun"; continue; }
    cmp -s <(strip "$r") <(strip "$work/out/$rel") || fail "killed at ${delay}s: $rel differs"
    compared=$((compared + 1))
  done < <(find "$work/ref" -name '[!.]*.json' ! -name 'summary*' -print0)
  ((compared > 0)) || fail "no results to compare in $work/ref"
  echo "  killed at ${delay}s: $complete complete results; after the rerun $compared results equal to one run's"
done
echo "SIGKILL during batch: $kills kills, $((failures - before)) failures"

# ---- 3. output faults ----
before=$failures
walk="$data/cmu/02_01.bvh"
"$kp" extract "$walk" -o /dev/full >/dev/null 2>&1
rc=$?
[ $rc -eq 3 ] || fail "-o /dev/full: exit $rc, expected 3"
"$kp" extract "$walk" -o /proc/keypose-cannot-be-here.json >/dev/null 2>&1
rc=$?
[ $rc -eq 3 ] || fail "-o into a folder that takes no files: exit $rc, expected 3"
echo old >"$work/target.json"
ln -s target.json "$work/link.json"
"$kp" extract "$walk" -o "$work/link.json" >/dev/null 2>&1 || fail "-o through a symlink failed"
[ -L "$work/link.json" ] || fail "the symlink output was replaced by a file"
jq -e .keys "$work/target.json" >/dev/null 2>&1 || fail "the symlink's target did not get the result"
"$kp" extract "$walk" -o /dev/null >/dev/null 2>&1 || fail "-o /dev/null failed"
[ -c /dev/null ] || fail "/dev/null is no longer a character device"
mkfifo "$work/stuck.bvh"
timeout 10 "$kp" info "$work/stuck.bvh" >/dev/null 2>&1
rc=$?
[ $rc -eq 2 ] || fail "a FIFO input: exit $rc, expected 2 at once"
echo "output faults: 5 cases, $((failures - before)) failures"

if ((failures > 0)); then
  echo "fault sweep: $failures failures" >&2
  exit 1
fi
echo "fault sweep: all checks passed"
