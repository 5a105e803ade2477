#!/usr/bin/env bash
# Runs `keypose batch` on a Slurm cluster: a job array of N tasks, task I running
# `keypose batch INPUTS --shard I/N -o OUTDIR`, then a job that waits for all of them (afterok) and
# runs `keypose batch --merge OUTDIR -o OUTDIR`, so OUTDIR/summary.json covers every file.
# docs/scale.md is the manual. The inputs and OUTDIR must be on a file system every node sees.
#
#   scripts/slurm-batch.sh -n N -o OUTDIR [--keypose BIN] [--cpus C] [--wait] [--sbatch ARG]... \
#       -- INPUTS... [extract options of keypose batch]
set -euo pipefail

usage() {
  sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 1
}

shards=""
outdir=""
keypose_bin="keypose"
cpus=1
wait_for_merge=0
sbatch_args=()
while (($#)); do
  case "$1" in
    -n) shards="${2:?-n needs a number}"; shift 2 ;;
    -o) outdir="${2:?-o needs a folder}"; shift 2 ;;
    --keypose) keypose_bin="${2:?--keypose needs a path}"; shift 2 ;;
    --cpus) cpus="${2:?--cpus needs a number}"; shift 2 ;;
    --wait) wait_for_merge=1; shift ;;
    --sbatch) sbatch_args+=("${2:?--sbatch needs an argument}"); shift 2 ;;
    --) shift; break ;;
    -h|--help) usage ;;
    *) echo "slurm-batch.sh: unknown option $1 (inputs go after --)" >&2; exit 1 ;;
  esac
done
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || { echo "slurm-batch.sh: -n must be a positive number of shards" >&2; exit 1; }
[[ "$cpus" =~ ^[1-9][0-9]*$ ]] || { echo "slurm-batch.sh: --cpus must be a positive number" >&2; exit 1; }
[ -n "$outdir" ] || { echo "slurm-batch.sh: -o OUTDIR is required" >&2; exit 1; }
(($#)) || { echo "slurm-batch.sh: give the inputs after --" >&2; exit 1; }
command -v sbatch >/dev/null || { echo "slurm-batch.sh: sbatch not found (Debian: slurm-client)" >&2; exit 1; }
# The jobs run elsewhere and later: every path they see must be absolute.
keypose_bin="$(command -v "$keypose_bin" || true)"
[ -x "$keypose_bin" ] || { echo "slurm-batch.sh: keypose binary not found (--keypose BIN)" >&2; exit 1; }
keypose_bin="$(realpath "$keypose_bin")"
mkdir -p "$outdir/slurm"
outdir="$(realpath "$outdir")"
args=()
for a in "$@"; do
  if [ -e "$a" ]; then args+=("$(realpath "$a")"); else args+=("$a"); fi
done

quoted="$(printf ' %q' "${args[@]}")"
# SLURM_ARRAY_TASK_ID is left for the task's shell to expand.
shard_cmd="$(printf '%q' "$keypose_bin") batch${quoted} -o $(printf '%q' "$outdir") --jobs $cpus --shard \"\$SLURM_ARRAY_TASK_ID/$shards\""
merge_cmd="$(printf '%q' "$keypose_bin") batch --merge $(printf '%q' "$outdir") -o $(printf '%q' "$outdir")"

array_id="$(sbatch --parsable "${sbatch_args[@]}" --job-name=keypose-shard --array="0-$((shards - 1))" \
  --cpus-per-task="$cpus" --output="$outdir/slurm/shard-%a.out" --wrap="$shard_cmd")"
array_id="${array_id%%;*}"
merge_opts=(--parsable "${sbatch_args[@]}" --job-name=keypose-merge --dependency="afterok:$array_id"
            --kill-on-invalid-dep=yes --output="$outdir/slurm/merge.out")
((wait_for_merge)) && merge_opts+=(--wait)
echo "slurm-batch.sh: job array $array_id ($shards shards) submitted; merge waits for it" >&2
# With --wait sbatch returns when the merge job ends (a failed shard cancels it).
merge_status=0
merge_id="$(sbatch "${merge_opts[@]}" --wrap="$merge_cmd")" || merge_status=$?
merge_id="${merge_id%%;*}"
echo "$array_id $merge_id"
if ((wait_for_merge)); then
  # A merge cancelled before it ran leaves sbatch --wait with exit code 0: ask for its state.
  state="$(scontrol show job "$merge_id" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | head -1)"
  if ((merge_status != 0)) || [ "$state" != "JobState=COMPLETED" ]; then
    echo "slurm-batch.sh: merge job $merge_id ended ${state:-in an unknown state} (exit $merge_status);" \
         "shard logs in $outdir/slurm/" >&2
    exit 1
  fi
fi
