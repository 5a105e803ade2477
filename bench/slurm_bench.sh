#!/usr/bin/env bash
# The Slurm job array on the 200-file set (issue 29): starts a real single-node Slurm on localhost
# (munged, slurmctld, slurmd, as python/tests/slurm_cluster_test.sh does; needs root and Debian's
# slurm-wlm and munge; /work/shared/docs/slurm-single-node.md), runs part 3 of
# bench/dataset_bench.sh in it (scripts/slurm-batch.sh -n 1 and -n 2 with --wait, each a whole run
# from submission to the merged summary, alternated), and stops the daemons it started.
#
#   bench/slurm_bench.sh [dataset_bench.sh options] KEYPOSE PYTHONPATH_DIR
#   e.g. bench/slurm_bench.sh -c 8 -r 3 build/ci/keypose build/ci/python
set -euo pipefail
for tool in munged mungekey slurmctld slurmd sbatch sinfo; do
  command -v "$tool" > /dev/null || { echo "slurm_bench.sh: $tool not installed (Debian: slurm-wlm munge)" >&2; exit 2; }
done
[ "$(id -u)" -eq 0 ] || { echo "slurm_bench.sh: slurmd needs root (SlurmUser=root)" >&2; exit 2; }
here="$(cd "$(dirname "$0")" && pwd)"

S="$(mktemp -d /tmp/keypose-slurm.XXXXXX)"  # short: the munge socket path must fit 108 bytes
chmod 755 "$S"
pids=()
stop() {  # slurmd, then slurmctld, then munged: by the PIDs started here, each waited for
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    kill "${pids[i]}" 2> /dev/null || true
    for _ in $(seq 1 100); do kill -0 "${pids[i]}" 2> /dev/null || break; sleep 0.1; done
    kill -9 "${pids[i]}" 2> /dev/null || true
  done
  rm -rf "$S"
}
trap stop EXIT
mkdir -p "$S"/{munge,state,spool,log}
chmod 755 "$S/munge"
mungekey -c -k "$S/munge/munge.key" > /dev/null
munged -F --socket="$S/munge/munge.socket" --key-file="$S/munge/munge.key" --log-file="$S/munge/munged.log" \
  --pid-file="$S/munge/munged.pid" --seed-file="$S/munge/munged.seed" 2> "$S/munge/munged.err" &
pids+=($!)
for _ in $(seq 1 100); do [ -S "$S/munge/munge.socket" ] && break; sleep 0.1; done
[ -S "$S/munge/munge.socket" ] || { echo "slurm_bench.sh: munged did not create its socket" >&2; exit 2; }
cat > "$S/slurm.conf" << CONF
ClusterName=keyposebench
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
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=1000 State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$S/slurm.conf"
slurmctld -D -f "$SLURM_CONF" > "$S/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N localhost -f "$SLURM_CONF" > "$S/log/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 1 300); do sinfo -h -o %t 2> /dev/null | grep -qx idle && break; sleep 0.1; done
sinfo -h -o %t 2> /dev/null | grep -qx idle || { echo "slurm_bench.sh: the node did not come up idle" >&2; exit 2; }
echo "slurm_bench.sh: slurm up: $(sinfo -h -o '%P %D %t %c')"
# Not exec: the trap must stop the daemons afterwards.
bash "$here/dataset_bench.sh" -P 3 "$@"
