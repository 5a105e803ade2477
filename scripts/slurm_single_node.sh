#!/usr/bin/env bash
# A real single-node Slurm on localhost (munged, slurmctld, slurmd; no cgroups), for the Slurm
# test (python/tests/slurm_cluster_test.sh) and benchmark (bench/slurm_bench.sh); the steps are
# those of /work/shared/docs/slurm-single-node.md. Sourced, not run:
#
#   source scripts/slurm_single_node.sh
#   slurm_single_node_start NAME CPUS      # prints "slurm up: ..." or returns 1 with a message
#   ... sbatch / sinfo with the exported SLURM_CONF ...
#   (slurm_single_node_stop runs on EXIT)
#
# Needs root (SlurmUser=root) and Debian's slurm-wlm and munge: the caller checks and says so,
# each in its own way (the test skips, the benchmark refuses). Everything lives in one short
# temporary folder, $SLURM_SINGLE_NODE_DIR, removed at the end: the munge socket path must fit a
# sockaddr_un (108 bytes).

slurm_single_node_pids=()

slurm_single_node_stop() {  # slurmd, then slurmctld, then munged: by the PIDs started, each waited for
  local i
  for ((i = ${#slurm_single_node_pids[@]} - 1; i >= 0; i--)); do
    kill "${slurm_single_node_pids[i]}" 2> /dev/null || true
    for _ in $(seq 1 100); do kill -0 "${slurm_single_node_pids[i]}" 2> /dev/null || break; sleep 0.1; done
    kill -9 "${slurm_single_node_pids[i]}" 2> /dev/null || true
  done
  slurm_single_node_pids=()
  [ -n "${SLURM_SINGLE_NODE_DIR:-}" ] && rm -rf "$SLURM_SINGLE_NODE_DIR"
  return 0
}

# slurm_single_node_start CLUSTER_NAME CPUS: starts the daemons, exports SLURM_CONF, waits until
# the node is idle. On failure prints why (and the daemons' log tails) to stderr and returns 1.
slurm_single_node_start() {
  local name="$1" cpus="$2" S
  S="$(mktemp -d /tmp/keypose-slurm.XXXXXX)"
  SLURM_SINGLE_NODE_DIR="$S"
  trap slurm_single_node_stop EXIT
  chmod 755 "$S"  # munged wants execute permission for all on every folder above its socket
  mkdir -p "$S"/{munge,state,spool,log}
  chmod 755 "$S/munge"
  mungekey -c -k "$S/munge/munge.key" > /dev/null || { echo "slurm: mungekey failed" >&2; return 1; }
  munged -F --socket="$S/munge/munge.socket" --key-file="$S/munge/munge.key" --log-file="$S/munge/munged.log" \
    --pid-file="$S/munge/munged.pid" --seed-file="$S/munge/munged.seed" 2> "$S/munge/munged.err" &
  slurm_single_node_pids+=($!)
  for _ in $(seq 1 100); do [ -S "$S/munge/munge.socket" ] && break; sleep 0.1; done
  [ -S "$S/munge/munge.socket" ] || { echo "slurm: munged did not create its socket" >&2; slurm_single_node_logs; return 1; }
  cat > "$S/slurm.conf" << CONF
ClusterName=$name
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
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=1000 State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF="$S/slurm.conf"
  slurmctld -D -f "$SLURM_CONF" > "$S/log/slurmctld.out" 2>&1 &
  slurm_single_node_pids+=($!)
  slurmd -D -N localhost -f "$SLURM_CONF" > "$S/log/slurmd.out" 2>&1 &
  slurm_single_node_pids+=($!)
  for _ in $(seq 1 300); do sinfo -h -o %t 2> /dev/null | grep -qx idle && break; sleep 0.1; done
  if ! sinfo -h -o %t 2> /dev/null | grep -qx idle; then
    echo "slurm: the node did not come up idle: $(sinfo -h 2>&1 || true)" >&2
    slurm_single_node_logs
    return 1
  fi
  echo "slurm up: $(sinfo -h -o '%P %D %t %c')"
}

slurm_single_node_logs() {  # the last lines of every daemon log, to stderr
  local f
  shopt -s nullglob
  for f in "$SLURM_SINGLE_NODE_DIR"/log/* "$SLURM_SINGLE_NODE_DIR"/munge/munged.log; do
    echo "--- $f" >&2
    tail -n 20 "$f" >&2
  done
}
