#!/usr/bin/env bash
# Parallelism where it shows (issue 29): a dataset of at least 200 motion files, the shared CMU
# files laid out COPIES times under new names (hard links, else copies) in a temporary folder, and
# on it, each as a whole run (a process, or a cluster from start to result):
#   1. `keypose batch SET -o OUT --jobs 1` and `--jobs 2` (alternated, ROUNDS rounds);
#   2. keypose.dask.batch on a LocalCluster of 1 and of 2 workers, `python3 -c` started whole,
#      cluster start-up included (its batch alone is printed too), in the layouts of -L (default
#      "tasks fork threads"): "tasks", worker processes (one thread each) started by Debian's
#      default multiprocessing method, spawn, the files as the package sends them
#      (keypose.dask.TASKS_PER_THREAD tasks per worker thread); "fork", the same with the workers
#      forked (dask config distributed.worker.multiprocessing-method, docs/scale.md); "per-file",
#      spawned workers and one task per file (the layout before); "threads", one in-process worker
#      of 1 and 2 threads (processes=False: the workers are threads of the script's own process).
#      bench/dask_phases.py times the phases of such a run one by one;
#   3. the Slurm job array of scripts/slurm-batch.sh with 1 and 2 tasks (-n 1, -n 2, each with its
#      merge job), from submission to the merged summary.json, when a Slurm cluster answers
#      (`sinfo`; else skipped with the reason; bench/slurm_bench.sh starts one);
#   4. peak RSS of a one-job batch over the whole set against one over the 25 files alone.
# Times are medians [min-max] over ROUNDS; the speed-ups are the medians' ratios. Minor page
# faults and peak RSS (/usr/bin/time) are printed beside the times: they do not depend on the
# machine's load, the times do.
#
#   bench/dataset_bench.sh [-c COPIES] [-r ROUNDS] [-d DATA_DIR] [-p PYTHON] [-P PARTS] [-L LAYOUTS] KEYPOSE PYTHONPATH_DIR
#   e.g. bench/dataset_bench.sh -c 8 -r 3 build/release/keypose build/release/python
# -P: the parts to run, e.g. -P 3 (default 1234). bench/slurm_bench.sh starts a single-node Slurm
# and runs part 3 in it.
set -euo pipefail
. "$(dirname "$0")/lib.sh"
copies=8
rounds=3
data="${KEYPOSE_DATA:-$(dirname "$0")/../../shared/data}/cmu"
python=/usr/bin/python3
parts=1234
layouts="tasks fork threads"
bench_options "c=copies r=rounds d=data p=python P=parts L=layouts" "$@"
bench_keypose_python "bench/dataset_bench.sh [-c COPIES] [-r ROUNDS] [-d DATA_DIR] [-p PYTHON] [-P PARTS] [-L LAYOUTS] KEYPOSE PYTHONPATH_DIR" "${bench_operands[@]}"
here="$(cd "$(dirname "$0")/.." && pwd)"
bench_scratch

# The dataset: copy K of every file as SET/cK/cK_NAME (new names, so no result is shared).
set_dir="$scratch/set"
for ((k = 1; k <= copies; ++k)); do
  mkdir -p "$set_dir/c$k"
  for f in "$data"/*; do
    [ -f "$f" ] || continue
    ln "$f" "$set_dir/c$k/c${k}_$(basename "$f")" 2> /dev/null || cp "$f" "$set_dir/c$k/c${k}_$(basename "$f")"
  done
done
files=$(find "$set_dir" -type f | wc -l)
echo "dataset_bench.sh: $files files ($copies copies of $data), $rounds rounds; $(bench_load)"
((files >= 200)) || echo "dataset_bench.sh: note: fewer than 200 files (-c $copies)"

# measure NAME CMD...: appends "seconds faults peak_kb" to $scratch/NAME.
measure() { bench_measure "$1" '%e %R %M' "${@:2}"; }
report() {  # report NAME: one line of time, faults, RSS
  printf '%-22s wall %s s, minor faults %s, peak RSS %s KB\n' "$1" "$(bench_stat "$1" 1)" "$(bench_stat "$1" 2)" \
    "$(bench_stat "$1" 3)"
}
speedup() { awk -v a="$(bench_median "$1" 1)" -v b="$(bench_median "$2" 1)" 'BEGIN { printf "%.2f", a / b }'; }
part() { [[ "$parts" == *"$1"* ]]; }

# 1. keypose batch, one job and two, alternated.
if part 1; then
  for ((r = 0; r < rounds; ++r)); do
    for jobs in 1 2; do
      rm -rf "$scratch/out"
      measure "batch_jobs$jobs" "$kp" batch "$set_dir" -o "$scratch/out" --jobs "$jobs"
    done
  done
  report batch_jobs1
  report batch_jobs2
  echo "batch --jobs 2 / --jobs 1 speed-up: $(speedup batch_jobs1 batch_jobs2)x (target >= 1.7)"
fi

# 2. keypose.dask.batch, the whole python3 process (LocalCluster start included).
# argv: workers, folder, layout: "tasks" (the package's), "fork" (the same, workers forked),
# "per-file" (one task per file), "threads" (one in-process worker with that many threads).
dask_run='
import sys, time
import dask, distributed, keypose.dask
workers, folder, layout = int(sys.argv[1]), sys.argv[2], sys.argv[3]
if layout == "per-file":
    keypose.dask.TASKS_PER_THREAD = 1 << 40  # as many tasks as files
if layout == "fork":
    dask.config.set({"distributed.worker.multiprocessing-method": "fork"})
processes = layout != "threads"
start = time.perf_counter()
with distributed.LocalCluster(n_workers=workers if processes else 1, threads_per_worker=1 if processes else workers,
                              processes=processes, dashboard_address=None) as cluster, \
        distributed.Client(cluster) as client:
    ready = time.perf_counter()
    rows = keypose.dask.batch([folder], client=client)
    done = time.perf_counter()
assert all(r["status"] == "ok" for r in rows), [r for r in rows if r["status"] != "ok"][:1]
print(f"{len(rows)} rows; cluster up {ready - start:.2f} s, batch {done - ready:.2f} s", file=sys.stderr)
'
if ! part 2; then
  :
elif PYTHONPATH="$pypath" "$python" -c 'import distributed' 2> /dev/null; then
  read -r -a layouts <<< "$layouts"
  for layout in "${layouts[@]}"; do
    [[ " tasks fork per-file threads " == *" $layout "* ]] || { echo "$bench_name: -L: no layout '$layout' (tasks fork per-file threads)" >&2; exit 1; }
  done
  for ((r = 0; r < rounds; ++r)); do
    for layout in "${layouts[@]}"; do
      for workers in 1 2; do
        PYTHONPATH="$pypath" measure "dask_${layout}_$workers" "$python" -c "$dask_run" "$workers" "$set_dir" "$layout"
        echo "  dask $layout, $workers worker(s), round $((r + 1)): $(tail -n 1 "$scratch/stderr")"
      done
    done
  done
  for layout in "${layouts[@]}"; do
    report "dask_${layout}_1"
    report "dask_${layout}_2"
    echo "dask $layout: 2 workers / 1 speed-up (whole runs): $(speedup "dask_${layout}_1" "dask_${layout}_2")x (target >= 1.6)"
  done
else
  echo "dask: skipped (python's distributed not importable with $python)"
fi

# 3. The Slurm job array (scripts/slurm-batch.sh) with 1 and 2 tasks, submitted and waited for.
if ! part 3; then
  :
elif command -v sbatch > /dev/null && sinfo -h > /dev/null 2>&1; then
  # From submission until the merge job has written summary.json (polled every 50 ms; sbatch --wait
  # polls the job's state every few seconds, which measured 10.6 s for 1 and for 2 tasks alike),
  # then until the queue is empty again before the next run.
  slurm_run='
  "$1" -n "$2" -o "$3" --keypose "$4" -- "$5" > /dev/null
  for _ in $(seq 1 6000); do [ -f "$3/summary.json" ] && exit 0; sleep 0.05; done
  echo "no $3/summary.json after 300 s: $(scontrol show job 2>&1 | grep -E "JobId|JobState|Reason")" >&2
  exit 1'
  for ((r = 0; r < rounds; ++r)); do
    for tasks in 1 2; do
      rm -rf "$scratch/slurm_out"
      measure "slurm_tasks$tasks" bash -c "$slurm_run" slurm_run "$here/scripts/slurm-batch.sh" "$tasks" \
        "$scratch/slurm_out" "$kp" "$set_dir"
      for _ in $(seq 1 600); do [ -z "$(squeue -h 2> /dev/null)" ] && break; sleep 0.1; done
    done
  done
  report slurm_tasks1
  report slurm_tasks2
  echo "slurm 2 tasks / 1 speed-up (submission to merged summary): $(speedup slurm_tasks1 slurm_tasks2)x"
  echo "(the minor faults and RSS of a Slurm run are those of the submitting shell, not of the jobs)"
else
  echo "slurm: skipped (no cluster answers sinfo here; bench/slurm_bench.sh starts one, docs/scale.md)"
fi

# 4. Peak RSS of a one-job batch: the whole set against the 25 files alone.
part 4 || { echo "dataset_bench.sh: load average at the end $(cut -d' ' -f1-3 /proc/loadavg)"; exit 0; }
for ((r = 0; r < rounds; ++r)); do
  rm -rf "$scratch/out"
  measure rss_set "$kp" batch "$set_dir" -o "$scratch/out" --jobs 1
  rm -rf "$scratch/out"
  measure rss_25 "$kp" batch "$data" -o "$scratch/out" --jobs 1
done
report rss_set
report rss_25
awk -v a="$(bench_median rss_set 3)" -v b="$(bench_median rss_25 3)" -v n="$files" \
  'BEGIN { printf "peak RSS of batch --jobs 1: %d files %.1f MB, 25 files %.1f MB, difference %+.2f MB (target within 1 MB)\n", n, a * 1.024e-3, b * 1.024e-3, (a - b) * 1.024e-3 }'
echo "dataset_bench.sh: load average at the end $(cut -d' ' -f1-3 /proc/loadavg)"
