#!/usr/bin/env bash
# A real single-node Slurm on localhost (munged, slurmctld, slurmd; no cgroups), started and
# stopped here: scripts/slurm-batch.sh submits 4 shards of `keypose batch` over the CMU folder
# and a dependent merge; the merged summary must equal an unsharded run's (all but time_ms).
# Prints "SKIP: ..." and passes when Slurm, root or the data are missing.
#   slurm_cluster_test.sh KEYPOSE_BIN SLURM_BATCH_SCRIPT WORK_DIR
set -euo pipefail
bin="$1"; submit="$2"; work="$3"
for tool in munged mungekey slurmctld slurmd sbatch sinfo scontrol; do
  command -v "$tool" >/dev/null || { echo "SKIP: $tool not installed (Debian: slurm-wlm munge)"; exit 0; }
done
[ "$(id -u)" -eq 0 ] || { echo "SKIP: slurmd needs root (SlurmUser=root)"; exit 0; }
data="${KEYPOSE_DATA_DIR:-${KEYPOSE_DEFAULT_DATA_DIR:-}}"
[ -d "$data/cmu" ] || { echo "SKIP: no motion data in '$data' (KEYPOSE_DATA_DIR)"; exit 0; }
data="$(realpath "$data")"  # the unsharded run must name the files as the shards do

# The single-node Slurm of scripts/slurm_single_node.sh, stopped and removed on EXIT.
source "$(dirname "$0")/../../scripts/slurm_single_node.sh"
fail() {
  echo "FAIL: $*"
  slurm_single_node_logs 2>&1
  shopt -s nullglob
  for f in "$work"/sharded/slurm/*; do echo "--- $f"; tail -n 20 "$f"; done
  exit 1
}
slurm_single_node_start keyposetest 2 2>&1 || fail "single-node Slurm did not start"
S="$SLURM_SINGLE_NODE_DIR"

rm -rf "$work"
mkdir -p "$work"
# --wait: returns when the merge job ends; a failed shard cancels the merge (kill-on-invalid-dep).
ids="$(timeout 240 "$submit" -n 4 -o "$work/sharded" --keypose "$bin" --wait -- "$data/cmu")" ||
  fail "slurm-batch.sh failed: $(scontrol show job 2>&1 | grep -E 'JobId|JobState|Reason' || true)"
read -r array_id merge_id <<< "$ids"
echo "array job $array_id, merge job $merge_id"
for t in 0 1 2 3; do
  state="$(scontrol show job "${array_id}_$t" 2>/dev/null | grep -o 'JobState=[A-Z]*' | head -1)"
  [ "$state" = "JobState=COMPLETED" ] || fail "shard task $t: $state"
  [ -f "$work/sharded/summary.shard-$t-of-4.json" ] || fail "shard $t wrote no summary"
done
state="$(scontrol show job "$merge_id" | grep -o 'JobState=[A-Z]*' | head -1)"
[ "$state" = "JobState=COMPLETED" ] || fail "merge job: $state"

# A failing shard must not leave the merge pending forever: Slurm cancels it, --wait returns non-zero.
if fail_ids="$(timeout 120 "$submit" -n 2 -o "$work/failing" --keypose "$bin" --wait -- "$S/no-such-folder")"; then
  fail "slurm-batch.sh succeeded on a missing input"
fi
read -r fail_array fail_merge <<< "$fail_ids"
state="$(scontrol show job "$fail_merge" | grep -o 'JobState=[A-Z]*' | head -1)"
[ "$state" = "JobState=CANCELLED" ] || fail "merge after failed shards: $state, not CANCELLED"
echo "failed shards ($fail_array): merge job $fail_merge cancelled"

"$bin" batch "$data/cmu" -o "$work/whole" --jobs 2 > /dev/null
"${KEYPOSE_PYTHON:-python3}" - "$work/sharded/summary.json" "$work/whole/summary.json" <<'PY'
import json, sys
merged, whole = (json.load(open(p)) for p in sys.argv[1:])
def rows(summary):
    return {r["result"]: {k: v for k, v in r.items() if k != "time_ms"} for r in summary["results"]}
m, w = rows(merged), rows(whole)
assert merged["files"] == whole["files"] == 25, (merged["files"], whole["files"])
assert merged["failed"] == whole["failed"] == 0
assert m == w, [k for k in w if m.get(k) != w[k]]
print(f"merged summary of 4 Slurm shards equals the unsharded run: {len(m)} files, same keys and E")
PY
