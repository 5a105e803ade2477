#!/usr/bin/env python3
"""Speed of the Python package, as ratios against a baseline measured in the same run.

  1. read + extract of every file of a folder from Python in one warm process, against
     `keypose batch FOLDER --jobs 1 --force` as a subprocess (not what a user's script costs: a
     whole process against a whole process is bench/whole_process.sh), both with glibc's malloc
     defaults;
  2. extract on those motions from two Python threads against one (target: >= 1.6x, the GIL is
     released);
  3. keypose.dask.batch on a LocalCluster of 2 worker processes against 1 (target: >= 1.5x;
     cluster start-up not timed, one warm-up run first);
  4. (--only 4) a check that extract releases the GIL: how long a Python loop in the main thread
     stalls while another thread extracts, against a call that holds the GIL.

Each timing is the median of --repeat runs, baseline and candidate alternating.

  PYTHONPATH=build/release/python /usr/bin/python3 bench/python_bench.py \
      --keypose build/release/keypose --data ../shared/data/cmu [--repeat 5] [--only 1,2,3]
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time

import keypose


def median_time(fn, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), times


def alternate(a, b, repeat):
    """Median seconds of a and of b, run a, b, a, b, ... so that load changes hit both."""
    ta, tb = [], []
    for _ in range(repeat):
        for fn, out in ((a, ta), (b, tb)):
            start = time.perf_counter()
            fn()
            out.append(time.perf_counter() - start)
    return statistics.median(ta), statistics.median(tb)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--keypose", required=True, help="the keypose CLI binary")
    ap.add_argument("--data", required=True, help="a folder of motion files (../shared/data/cmu)")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--only", default="1,2,3")
    args = ap.parse_args()
    parts = set(args.only.split(","))
    paths = [p for p, _ in keypose.discover([args.data])]
    print(f"{len(paths)} files under {args.data}; {os.cpu_count()} CPUs; load average "
          f"{' '.join(f'{v:.1f}' for v in os.getloadavg())}")

    if "1" in parts:
        with tempfile.TemporaryDirectory() as out:
            def cli():
                subprocess.run([args.keypose, "batch", args.data, "-o", out, "--jobs", "1", "--force"],
                               check=True, capture_output=True)

            def python():
                for p in paths:
                    keypose.extract(keypose.read(p)).to_dict()

            t_cli, t_py = alternate(cli, python, args.repeat)
            print(f"1. one process: keypose batch --jobs 1 {t_cli:.3f} s, Python read+extract {t_py:.3f} s: "
                  f"Python / CLI = {t_py / t_cli:.3f} (target <= 1.2)")

    if "2" in parts:
        motions = [keypose.read(p) for p in paths]
        # Two halves of about equal work: largest first, each to the lighter thread.
        halves, loads = ([], []), [0, 0]
        for m in sorted(motions, key=lambda m: -m.frames):
            i = 0 if loads[0] <= loads[1] else 1
            halves[i].append(m)
            loads[i] += m.frames

        def run(ms):
            for m in ms:
                keypose.extract(m)

        def one_thread():
            run(motions)

        def two_threads():
            ts = [threading.Thread(target=run, args=(h,)) for h in halves]
            for t in ts:
                t.start()
            for t in ts:
                t.join()

        t1, t2 = alternate(one_thread, two_threads, args.repeat)
        # CPU time over wall time of the two-thread run: near 2 when both threads ran at once;
        # on a saturated machine it shows the share the process got.
        wall, cpu = time.perf_counter(), time.process_time()
        two_threads()
        share = (time.process_time() - cpu) / (time.perf_counter() - wall)
        print(f"2. threads: one {t1:.3f} s, two {t2:.3f} s: speed-up {t1 / t2:.2f}x (target >= 1.6); "
              f"CPU/wall of two threads {share:.2f}")

    if "3" in parts:
        import distributed
        from keypose import dask as keypose_dask

        medians = {}
        for workers in (1, 2):
            with distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                          dashboard_address=None) as cluster, distributed.Client(cluster) as client:
                keypose_dask.batch([args.data], client=client)  # warm-up: imports on the workers
                medians[workers], _ = median_time(lambda: keypose_dask.batch([args.data], client=client), args.repeat)
        print(f"3. dask: 1 worker {medians[1]:.3f} s, 2 workers {medians[2]:.3f} s: "
              f"speed-up {medians[1] / medians[2]:.2f}x (target >= 1.5)")
    if "4" in parts:
        # 4. Is the GIL released? The main thread goes round a Python loop while another thread
        # extracts; a call that held the GIL would stop the loop for its whole duration.
        import re

        big = keypose.read(max(paths, key=os.path.getsize))
        holds_gil = re.compile(r"(a+)+$")
        for name, work in (("3 extractions", lambda: [keypose.extract(big, method="uniform", keys=50, interp="slerp")
                                                      for _ in range(3)]),
                           ("a regular expression (holds the GIL)", lambda: holds_gil.match("a" * 24 + "b"))):
            finished = threading.Event()
            worker = threading.Thread(target=lambda: (work(), finished.set()))
            longest, rounds, start = 0.0, 0, time.perf_counter()
            last = start
            worker.start()
            while not finished.is_set():
                now = time.perf_counter()
                longest, last, rounds = max(longest, now - last), now, rounds + 1
            worker.join()
            print(f"4. GIL: during {name} ({time.perf_counter() - start:.2f} s) the main thread went round "
                  f"{rounds} times, longest pause {longest * 1000:.0f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
