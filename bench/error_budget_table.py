#!/usr/bin/env python3
"""Error-budget tables of docs/results.md: the keys needed to keep every joint of every analysed
frame within 1, 2 and 5 cm (--max-error) for the walk and three other CMU motions, by the exact
budget (--method optimal), greedy removal (--method greedy) and the bisection over the key count of
E-optimal keys that --method optimal used before (replayed here with --keys N, the same search:
lo = 2, hi = frames, the smallest N whose E-optimal keys meet the bound); then the exact budget
with slerp and cubic interpolation, and the exact and greedy budgets on the longest CMU file,
01_06, with their wall times.

usage: bench/error_budget_table.py [--keypose PATH] [--data DIR] [--skip-long]

PATH defaults to $KEYPOSE or build/release/keypose; DIR to $KEYPOSE_DATA_DIR or ../shared/data.
Every number comes from `keypose extract --json`; wall times are those of the whole command.
"""

import argparse
import json
import os
import subprocess
import time

MOTIONS = [
    ("Walk", "cmu/02_01.bvh"),
    ("Run", "cmu/02_03.bvh"),
    ("Jump", "cmu/02_04.bvh"),
    ("Dance", "cmu/05_02.bvh"),
]
LONG = ("Playground (longest)", "cmu/01_06.bvh")
BUDGETS_CM = [1, 2, 5]


def extract(keypose, path, args):
    start = time.monotonic()
    out = subprocess.run([keypose, "extract", path, "--json"] + args, check=True, capture_output=True, text=True)
    j = json.loads(out.stdout)
    j["wall_s"] = time.monotonic() - start
    return j


def bisection(keypose, path, cm):
    """The old --method optimal --max-error: bisection over the key count of E-optimal keys."""
    frames = extract(keypose, path, ["--method", "uniform", "--keys", "2"])["frames"]
    lo, hi, at_hi = 2, frames, None
    while lo < hi:
        mid = lo + (hi - lo) // 2
        j = extract(keypose, path, ["--method", "optimal", "--keys", str(mid)])
        if j["error"]["position_max_cm"] <= cm:
            hi, at_hi = mid, j
        else:
            lo = mid + 1
    if at_hi is None or at_hi["key_count"] != hi:
        at_hi = extract(keypose, path, ["--method", "optimal", "--keys", str(hi)])
    return at_hi


def cell(j):
    return "%d (%.2f)" % (j["key_count"], j["error"]["position_max_cm"])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--keypose", default=os.environ.get("KEYPOSE", "build/release/keypose"))
    ap.add_argument("--data", default=os.environ.get("KEYPOSE_DATA_DIR", "../shared/data"))
    ap.add_argument("--skip-long", action="store_true", help="leave out the 01_06 rows")
    a = ap.parse_args()

    print("| motion | file | frames | method | 1 cm | 2 cm | 5 cm |")
    print("|---|---|---:|---|---:|---:|---:|")
    for name, rel in MOTIONS:
        path = os.path.join(a.data, rel)
        rows = {"exact (optimal)": [], "greedy": [], "bisection (optimal before)": []}
        frames = 0
        for cm in BUDGETS_CM:
            exact = extract(a.keypose, path, ["--method", "optimal", "--max-error", str(cm)])
            frames = exact["frames"]
            rows["exact (optimal)"].append(cell(exact))
            rows["greedy"].append(cell(extract(a.keypose, path, ["--method", "greedy", "--max-error", str(cm)])))
            rows["bisection (optimal before)"].append(cell(bisection(a.keypose, path, cm)))
        for method, cells in rows.items():
            print("| %s | %s | %d | %s | %s |" % (name, rel, frames, method, " | ".join(cells)))

    print("\n| motion | interp | 1 cm | 2 cm | 5 cm |")
    print("|---|---|---:|---:|---:|")
    for name, rel in MOTIONS:
        path = os.path.join(a.data, rel)
        for interp in ["linear", "slerp", "cubic"]:
            cells = [cell(extract(a.keypose, path, ["--method", "optimal", "--interp", interp, "--max-error", str(cm)]))
                     for cm in BUDGETS_CM]
            print("| %s | %s | %s |" % (name, interp, " | ".join(cells)))

    if a.skip_long:
        return
    name, rel = LONG
    path = os.path.join(a.data, rel)
    print("\n| %s | cm | keys (max cm) | select (s) | whole command, wall (s) |" % rel)
    print("|---|---:|---:|---:|---:|")
    for method in ["optimal", "greedy"]:
        for cm in BUDGETS_CM:
            j = extract(a.keypose, path, ["--method", method, "--max-error", str(cm)])
            print("| %s | %d | %s | %.2f | %.1f |" % (method, cm, cell(j), j["timing_ms"]["select"] / 1000.0,
                                                    j["wall_s"]))


if __name__ == "__main__":
    main()
