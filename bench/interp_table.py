#!/usr/bin/env python3
"""Interpolation table of docs/results.md: for the walk and three other CMU motions, the keys the
paper's selector (cosine) needs to keep every joint within 1, 2 and 5 cm (--max-error) with
--interp linear, slerp and cubic, and E and the position error (mean / max cm) at the paper's key
count (cosine, alpha = 0.95).

usage: bench/interp_table.py [--keypose PATH] [--data DIR]

PATH defaults to $KEYPOSE or build/keypose; DIR to $KEYPOSE_DATA_DIR or ../shared/data. Every
number comes from `keypose extract --json`.
"""

import argparse
import json
import os
import subprocess

MOTIONS = [
    ("Walk", "cmu/02_01.bvh"),
    ("Run", "cmu/02_03.bvh"),
    ("Jump", "cmu/02_04.bvh"),
    ("Dance", "cmu/05_02.bvh"),
]
INTERPS = ["linear", "slerp", "cubic"]
BUDGETS_CM = [1, 2, 5]


def extract(keypose, path, args):
    out = subprocess.run([keypose, "extract", path, "--json"] + args, check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--keypose", default=os.environ.get("KEYPOSE", "build/keypose"))
    ap.add_argument("--data", default=os.environ.get("KEYPOSE_DATA_DIR", "../shared/data"))
    a = ap.parse_args()
    print("### Keys needed for a position budget (cosine, --max-error CM)\n")
    print("| motion | file | interp | 1 cm | 2 cm | 5 cm |")
    print("|---|---|---|---:|---:|---:|")
    for name, rel in MOTIONS:
        path = os.path.join(a.data, rel)
        for interp in INTERPS:
            cells = []
            for cm in BUDGETS_CM:
                j = extract(a.keypose, path, ["--interp", interp, "--max-error", str(cm)])
                cells.append("%d (%.2f)" % (j["key_count"], j["error"]["position_max_cm"]))
            print("| %s | %s | %s | %s |" % (name, rel, interp, " | ".join(cells)))
    print("\n### At the paper's key count (cosine, alpha = 0.95)\n")
    print("| motion | keys | interp | E | mean cm | max cm |")
    print("|---|---:|---|---:|---:|---:|")
    for name, rel in MOTIONS:
        path = os.path.join(a.data, rel)
        for interp in INTERPS:
            j = extract(a.keypose, path, ["--interp", interp])
            e = j["error"]
            print("| %s | %d | %s | %.2f | %.3f | %.3f |" % (name, j["key_count"], interp, e["paper_E"],
                                                        e["position_mean_cm"], e["position_max_cm"]))


if __name__ == "__main__":
    main()
