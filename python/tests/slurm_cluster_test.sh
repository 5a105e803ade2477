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

# A short path: the munge socket path must fit a sockaddr_un (108 bytes).
S="$(mktemp -d /tmp/keypose-slurm.XXXXXX)"
chmod 755 "$S"  # munged wants execute permission for all on every folder above its socket
pids=()
stop() {
  # slurmd, then slurmctld, then munged: by the PIDs started here, each waited for.
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    kill "${pids[i]}" 2>/dev/null || true
    for _ in $(seq 1 100); do kill -0 "${pids[i]}" 2>/dev/null || break; sleep 0.1; done
    kill -9 "${pids[i]}" 2>/dev/null || true
  done
  rm -rf "$S"
}
trap stop EXIT
fail() {
  echo "FAIL: $*"
  shopt -s nullglob
  for f in "$S"/log/* "$S"/munge/munged.log "$work"/sharded/slurm/*; do echo "--- $f"; tail -n 20 "$f"; done
  exit 1
}

mkdir -p "$S"/{munge,state,spool,log}
chmod 755 "$S/munge"
mungekey -c -k "$S/munge/munge.key" || fail "mungekey"
munged -F --socket="$S/munge/munge.socket" --key-file="$S/munge/munge.key" --log-file="$S/munge/munged.log" \
  --pid-file="$S/munge/munged.pid" --seed-file="$S/munge/munged.seed" &
pids+=($!)
for _ in $(seq 1 100); do [ -S "$S/munge/munge.socket" ] && break; sleep 0.1; done
[ -S "$S/munge/munge.socket" ] || fail "munged did not create its socket"

cat > "$S/slurm.conf" <<CONF
ClusterName=keyposetest
SlurmctldHost=localhost
AuthInfo=socket=$S/munge/munge.socket
SlurmUser=root
StateSaveLocation=$S/state
SlurmdSpoolDir=$S/spool
SlurmctldPidFile=$S/slurmctld.pid
SlurmdPidFile=$S/slurmd.pid
SlurmctldLogFile=$S/log/slurmctld.log
SlurmdLogFile=$S/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
SchedulerParameters=batch_sched_delay=0
SlurmdParameters=config_overrides
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 RealMemory=1000 State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$S/slurm.conf"
slurmctld -D -f "$SLURM_CONF" > "$S/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N localhost -f "$SLURM_CONF" > "$S/log/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 1 300); do sinfo -h -o %t 2>/dev/null | grep -qx idle && break; sleep 0.1; done
sinfo -h -o %t 2>/dev/null | grep -qx idle || fail "the node did not come up idle: $(sinfo -h 2>&1 || true)"
echo "slurm up: $(sinfo -h -o '%P %D %t %c')"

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
