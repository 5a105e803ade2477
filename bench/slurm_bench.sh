#!/usr/bin/env bash
# The Slurm job array on the 200-file set (issue 29): starts a real single-node Slurm on localhost
# (munged, slurmctld, slurmd: scripts/slurm_single_node.sh, as for python/tests/slurm_cluster_test.sh; needs root and Debian's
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

# The single-node Slurm of scripts/slurm_single_node.sh, stopped and removed on EXIT.
source "$here/../scripts/slurm_single_node.sh"
slurm_single_node_start keyposebench "$(nproc)" || { echo "slurm_bench.sh: Slurm did not start" >&2; exit 2; }
# Not exec: the trap must stop the daemons afterwards.
bash "$here/dataset_bench.sh" -P 3 "$@"
