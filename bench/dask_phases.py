#!/usr/bin/env python3
"""Where the time of a whole `keypose.dask.batch` run goes, phase by phase (issue 29).

Lays out a dataset (the files of --data, --copies times under new names, hard links in a temporary
folder, as bench/dataset_bench.sh does) and runs, as whole processes started in turn, a script that
marks the wall clock (time.time()) after each phase:

  interpreter   from the parent's spawn until the child's first statement (`python3 -c pass` whole
                is timed too, alternated with the runs)
  import        `import distributed`, then `import keypose.dask`
  cluster       LocalCluster(...) started (its workers up), then Client(cluster) connected
  warm          (layout "+warm" only) client.run(import keypose.dask) on every worker
  submit        client.map of keypose.dask's tasks (its _task_groups, TASKS_PER_THREAD per thread)
  batch         until every task has finished (distributed.wait)
  gather        client.gather of the rows
  close         client.close(), then cluster.close()
  exit          from the last mark until the parent sees the process end

Each task is keypose.dask._extract_rows wrapped to also return its worker's pid, its start and end
and how long `import keypose.dask` took there: the first task on a worker pays that import (the
workers import keypose only when the first task's function is unpickled) and its first files' fresh
memory (per worker process: with "threads" the one process's first task). Layouts (--layouts):
"spawn", "forkserver", "fork" (worker processes started by that multiprocessing method, dask config
distributed.worker.multiprocessing-method; Debian's distributed 2022.12 defaults to spawn),
"threads" (one in-process worker of N threads, processes=False), "spawn+warm" (client.run imports
keypose on every worker before the batch), "spawn+dashboard" (LocalCluster's default
dashboard_address instead of None), "+noprofile" after any of them (dask config
distributed.worker.profile.enabled False: no profiler thread sampling the worker every 10 ms). 1 and
2 workers alternate, --rounds rounds; medians [min-max] per phase (wall seconds), and CPU seconds
beside them, which depend less on the machine's load: the script's own process (time.process_time:
the client, and for "threads" the workers too) in all and during submit + batch, and all processes
of the run (the script's and its workers', getrusage of the children).

--tasks-per-thread 1,2,4,8: instead, in one warm cluster per worker count (and layout), alternates
batches with those TASKS_PER_THREAD values (0: one task per file), --rounds each after a warm-up.

  PYTHONPATH=build/ci/python /usr/bin/python3 bench/dask_phases.py --data ../shared/data/cmu \
      --copies 8 --rounds 5 [--layouts spawn,fork,threads] [--tasks-per-thread 1,2,4,8,0]
"""

import time

_T0 = time.time()  # the child's first statement: everything before is interpreter start-up

import json  # noqa: E402
import os  # noqa: E402
import sys  # noqa: E402

PHASES = ["interpreter", "import distributed", "import keypose.dask", "cluster start", "client connect", "warm",
          "submit", "batch", "gather", "client close", "cluster close", "exit"]


def _instrumented_rows(paths, names, extract_options):
    """One task: keypose.dask._extract_rows, with the worker's pid, the task's start and end and the
    time `import keypose.dask` took on this worker (0 once imported). Pickled by value (it lives in
    __main__), so unpickling it imports nothing."""
    import importlib
    import os as _os
    import sys as _sys
    import time as _time
    start = _time.time()
    fresh = "keypose.dask" not in _sys.modules
    module = importlib.import_module("keypose.dask")
    imported = _time.time()
    rows = module._extract_rows(paths, names, extract_options)
    return rows, {"pid": _os.getpid(), "start": start, "import_s": imported - start if fresh else 0.0,
                  "end": _time.time(), "files": len(paths)}


def _cluster(layout, workers):
    import dask
    import distributed
    method = layout.split("+")[0]
    if method in ("spawn", "fork", "forkserver"):
        dask.config.set({"distributed.worker.multiprocessing-method": method})
    if "+noprofile" in layout:  # the workers' statistical profiler (a thread sampling every 10 ms) off
        dask.config.set({"distributed.worker.profile.enabled": False})
    kwargs = {} if "+dashboard" in layout else {"dashboard_address": None}
    if method == "threads":
        return distributed.LocalCluster(n_workers=1, threads_per_worker=workers, processes=False, **kwargs)
    return distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, **kwargs)


def child(spec):
    """A whole run: prints one JSON line of phase marks (absolute time.time()) and task records."""
    marks = {"child start": _T0}
    cpu = {"child start": time.process_time()}

    def mark(name):
        marks[name] = time.time()
        cpu[name] = time.process_time()
    import distributed
    mark("import distributed")
    import keypose.dask
    mark("import keypose.dask")
    cluster = _cluster(spec["layout"], spec["workers"])
    mark("cluster start")
    client = distributed.Client(cluster)
    mark("client connect")
    if "+warm" in spec["layout"]:
        client.run(lambda: __import__("keypose.dask"))
    mark("warm")
    inputs = keypose.discover([spec["folder"]])
    threads = sum(client.nthreads().values()) or 1
    groups = keypose.dask._task_groups(len(inputs), threads)
    futures = client.map(_instrumented_rows, [[inputs[i][0] for i in g] for g in groups],
                         [[inputs[i][1] for i in g] for g in groups], [{}] * len(groups), pure=False)
    mark("submit")
    distributed.wait(futures)
    mark("batch")
    results = client.gather(futures)
    mark("gather")
    rows = [r for rs, _ in results for r in rs]
    assert len(rows) == len(inputs) and all(r["status"] == "ok" for r in rows)
    client.close()
    mark("client close")
    cluster.close()
    mark("cluster close")
    print(json.dumps({"marks": marks, "cpu": cpu, "tasks": [t for _, t in results]}), flush=True)


def child_tasks_per_thread(spec):
    """One warm cluster: a warm-up batch, then --rounds batches per TASKS_PER_THREAD value, alternated."""
    import distributed
    import keypose.dask
    times = {str(v): [] for v in spec["values"]}
    with _cluster(spec["layout"], spec["workers"]) as cluster, distributed.Client(cluster) as client:
        keypose.dask.batch([spec["folder"]], client=client)
        for _ in range(spec["rounds"]):
            for v in spec["values"]:
                keypose.dask.TASKS_PER_THREAD = v if v > 0 else 1 << 40  # 0: one task per file
                start = time.perf_counter()
                rows = keypose.dask.batch([spec["folder"]], client=client)
                times[str(v)].append(time.perf_counter() - start)
                assert all(r["status"] == "ok" for r in rows)
    print(json.dumps(times), flush=True)


def stat(values):
    v = sorted(values)
    n = len(v)
    median = v[n // 2] if n % 2 else (v[n // 2 - 1] + v[n // 2]) / 2
    return median, v[0], v[-1]


def fmt(values):
    m, lo, hi = stat(values)
    return f"{m:.3f} [{lo:.3f}-{hi:.3f}]"


def load():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--child":  # no argparse here: its import would be timed
        spec = json.loads(sys.argv[2])
        (child_tasks_per_thread if "values" in spec else child)(spec)
        return
    import argparse
    import subprocess
    import tempfile

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True, help="a folder of motion files (../shared/data/cmu)")
    ap.add_argument("--copies", type=int, default=8)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--layouts", default="spawn,forkserver,fork,threads,spawn+warm,spawn+dashboard")
    ap.add_argument("--tasks-per-thread", default="", help="e.g. 1,2,4,8,0 (0: one task per file)")
    args = ap.parse_args()

    with tempfile.TemporaryDirectory() as scratch:
        folder = os.path.join(scratch, "set")
        sources = sorted(f for f in os.listdir(args.data) if os.path.isfile(os.path.join(args.data, f)))
        for k in range(1, args.copies + 1):
            os.makedirs(os.path.join(folder, f"c{k}"))
            for f in sources:
                src, dst = os.path.join(args.data, f), os.path.join(folder, f"c{k}", f"c{k}_{f}")
                try:
                    os.link(src, dst)
                except OSError:
                    import shutil
                    shutil.copyfile(src, dst)
        files = len(sources) * args.copies
        layouts = args.layouts.split(",")
        for layout in layouts:
            base, *modifiers = layout.split("+")
            if base not in ("spawn", "forkserver", "fork", "threads") or \
                    not set(modifiers) <= {"warm", "dashboard", "noprofile"}:
                ap.error(f"--layouts: no layout {layout!r} (spawn, forkserver, fork or threads, each with "
                         "+warm, +dashboard or +noprofile)")
        print(f"dask_phases.py: {files} files ({args.copies} copies of {args.data}), {args.rounds} rounds, "
              f"{sys.executable}; {os.cpu_count()} CPUs, load average {load()}", flush=True)

        import resource

        def children_cpu():
            r = resource.getrusage(resource.RUSAGE_CHILDREN)
            return r.ru_utime + r.ru_stime

        def run(spec):
            cpu_before = children_cpu()
            start = time.time()
            done = subprocess.run([sys.executable, os.path.abspath(__file__), "--child", json.dumps(spec)],
                                  capture_output=True, text=True)
            end = time.time()
            if done.returncode != 0:
                sys.exit(f"dask_phases.py: {spec} failed:\n{done.stderr[-3000:]}")
            got = json.loads(done.stdout.strip().splitlines()[-1])
            got["all cpu"] = children_cpu() - cpu_before  # the script's and its workers' CPU seconds
            return start, end, got

        if args.tasks_per_thread:
            values = [int(v) for v in args.tasks_per_thread.split(",")]
            for layout in layouts:
                for workers in (1, 2):
                    _, _, times = run({"layout": layout, "workers": workers, "folder": folder,
                                       "values": values, "rounds": args.rounds})
                    print(f"{layout}, {workers} worker(s), the batch alone in a warm cluster, by TASKS_PER_THREAD "
                          f"(0: one task per file): " + ", ".join(f"{v}: {fmt(times[str(v)])} s" for v in values),
                          flush=True)
            print(f"dask_phases.py: load average at the end {load()}")
            return

        bare, phases, tasks = [], {}, {}
        for r in range(args.rounds):
            start = time.time()
            subprocess.run([sys.executable, "-c", "pass"], check=True)
            bare.append(time.time() - start)
            for layout in layouts:
                for workers in (1, 2):
                    start, end, got = run({"layout": layout, "workers": workers, "folder": folder})
                    m = got["marks"]
                    order = ["child start"] + PHASES[1:-1]
                    p = {"interpreter": m["child start"] - start, "exit": end - m["cluster close"],
                         "whole run": end - start}
                    for prev, cur in zip(order, order[1:]):
                        p[cur] = m[cur] - m[prev]
                    c = got["cpu"]
                    p["script CPU"] = c["cluster close"] - c["child start"]
                    p["all CPU"] = got["all cpu"]
                    p["batch script CPU"] = c["batch"] - c["warm"]
                    for name, value in p.items():
                        phases.setdefault((layout, workers), {}).setdefault(name, []).append(value)
                    # Per worker: its first task's import of keypose.dask and length against its later
                    # tasks' mean length per file; the first task's start after the submit.
                    by_pid = {}
                    for t in got["tasks"]:
                        by_pid.setdefault(t["pid"], []).append(t)
                    rec = tasks.setdefault((layout, workers), {"import": [], "first start": [], "first per file": [],
                                                               "later per file": [], "tasks": []})
                    for ts in by_pid.values():
                        ts.sort(key=lambda t: t["start"])
                        rec["import"].append(ts[0]["import_s"])
                        rec["first start"].append(ts[0]["start"] - m["submit"])
                        first = ts[0]
                        first_s = first["end"] - first["start"] - first["import_s"]
                        rec["first per file"].append(first_s / first["files"])
                        later = ts[1:]
                        if later:
                            rec["later per file"].append(sum(t["end"] - t["start"] for t in later)
                                                         / sum(t["files"] for t in later))
                    rec["tasks"].append(len(got["tasks"]))
            print(f"  round {r + 1} done, load average {load()}", flush=True)

        print(f"python3 -c pass (whole): {fmt(bare)} s")
        names = PHASES + ["whole run"]
        for layout in layouts:
            print(f"\n{layout}: seconds, median [min-max] of {args.rounds}")
            print(f"{'phase':<22} {'1 worker':<24} {'2 workers':<24}")
            for name in names:
                print(f"{name:<22} {fmt(phases[(layout, 1)][name]):<24} {fmt(phases[(layout, 2)][name]):<24}")
            for name in ("script CPU", "batch script CPU", "all CPU"):
                print(f"{name:<22} {fmt(phases[(layout, 1)][name]):<24} {fmt(phases[(layout, 2)][name]):<24}")
            fixed = {w: [sum(phases[(layout, w)][n][i] for n in names if n not in ("batch", "whole run"))
                         for i in range(args.rounds)] for w in (1, 2)}
            print(f"{'fixed (all but batch)':<22} {fmt(fixed[1]):<24} {fmt(fixed[2]):<24}")
            s_whole = stat(phases[(layout, 1)]["whole run"])[0] / stat(phases[(layout, 2)]["whole run"])[0]
            s_batch = stat(phases[(layout, 1)]["batch"])[0] / stat(phases[(layout, 2)]["batch"])[0]
            print(f"2 workers / 1: whole run {s_whole:.2f}x, batch {s_batch:.2f}x")
            for w in (1, 2):
                rec = tasks[(layout, w)]
                later = fmt(rec["later per file"]) if rec["later per file"] else "-"
                print(f"  {w} worker(s), {stat(rec['tasks'])[0]:.0f} tasks: per worker, keypose.dask import in its "
                      f"first task {fmt(rec['import'])} s; first task starts {fmt(rec['first start'])} s after "
                      f"the submit; per file: first task {fmt(rec['first per file'])} s, later tasks {later} s")
        print(f"\ndask_phases.py: load average at the end {load()}")


if __name__ == "__main__":
    main()
