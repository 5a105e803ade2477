#!/usr/bin/env python3
"""Measure Li et al.'s claims about the methods they cite, with the keypose CLI.

usage: bench/cited_claims.py [--keypose PATH] [--data DIR] [--seeds N] [--svg-dir DIR]

PATH defaults to $KEYPOSE or build/release/keypose; DIR to $KEYPOSE_DATA_DIR or ../shared/data.
Prints Markdown (the tables of docs/results.md, "The cited methods and the paper's claims"):

1. every selector on the walk, run, jump and kick at the paper's key count (the cosine method's
   count at alpha 0.95): keys, E, mean and max cm, wall time (`keypose compare FILE --json`);
2. over seeds 1..N for every seeded selector (kmeans, tsne, afsa, qpso) the min / median / max of
   E and of the mean cm (`keypose compare FILE --json --methods ... --seed S`), and how often the
   afsa cluster keys are out of time order before sorting (params order_inversions / order_pairs);
3. Table 2's layout (frames, keys, ratio, E) for the cosine method next to the same layout for
   the t-SNE method at the same count (Table 3 of the paper);
4. with --svg-dir: the jump's key-pose strips (`keypose render`) for cosine at alpha 0.95 and for
   tsne, saliency, afsa and qpso at the same count.

Only the Python standard library is used; every number comes from the keypose JSON.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys

FILES = [
    ("walk", "cmu/02_01.bvh", []),
    ("run", "cmu/02_03.bvh", []),
    ("jump", "cmu/02_04.bvh", []),
    # The Daz-friendly kick is in centimetres (docs/results.md).
    ("kick", "cmu-variants/daz/10_01.bvh", ["--unit-cm", "1"]),
]
TABLE2 = [
    ("Walk", "cmu/02_01.bvh"),
    ("Run", "cmu/02_03.bvh"),
    ("Jump", "cmu/02_04.bvh"),
    ("Kick (Daz)", "cmu-variants/daz/10_01.bvh"),
    ("Jump (Daz)", "cmu-variants/daz/13_13.bvh"),
]
SEEDED = ["kmeans", "tsne", "afsa", "qpso"]
STRIPS = ["cosine", "tsne", "saliency", "afsa", "qpso"]


def run_json(keypose, args):
    out = subprocess.run([keypose] + args, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def spread(values, digits):
    return " / ".join(f"{v:.{digits}f}" for v in (min(values), statistics.median(values), max(values)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--keypose", default=os.environ.get("KEYPOSE", "build/release/keypose"))
    ap.add_argument("--data", default=os.environ.get("KEYPOSE_DATA_DIR", "../shared/data"))
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--svg-dir", default="")
    a = ap.parse_args()
    kp = a.keypose

    print("### Every selector at the paper's key count (seed 1)\n")
    for name, rel, extra in FILES:
        path = os.path.join(a.data, rel)
        j = run_json(kp, ["compare", path, "--json"] + extra)
        print(f"**{name}** `{rel}` ({j['frames']} analysed frames, {j['keys']} keys)\n")
        print("| method | keys | paper E | mean cm | max cm | time ms |")
        print("|---|---:|---:|---:|---:|---:|")
        for m in j["methods"]:
            print(f"| {m['method']} | {m['key_count']} | {m['paper_E']:.1f} | {m['position_mean_cm']:.2f} | "
                  f"{m['position_max_cm']:.2f} | {m['time_ms']:.0f} |")
        print()

    print(f"### Seeds 1..{a.seeds}: min / median / max\n")
    print("| motion | method | paper E | mean cm | time ms (median) | afsa keys out of time order before sorting |")
    print("|---|---|---|---|---:|---|")
    for name, rel, extra in FILES:
        path = os.path.join(a.data, rel)
        runs = [run_json(kp, ["compare", path, "--json", "--methods", ",".join(SEEDED), "--seed", str(s)] + extra)
                for s in range(1, a.seeds + 1)]
        for method in SEEDED:
            rows = [next(m for m in r["methods"] if m["method"] == method) for r in runs]
            order = ""
            if method == "afsa":
                inv = sum(r["params"]["order_inversions"] for r in rows)
                pairs = sum(r["params"]["order_pairs"] for r in rows)
                order = f"{inv:.0f} of {pairs:.0f} pairs ({100 * inv / pairs:.0f} %)" if pairs else "-"
            print(f"| {name} | {method} | {spread([r['paper_E'] for r in rows], 1)} | "
                  f"{spread([r['position_mean_cm'] for r in rows], 2)} | "
                  f"{statistics.median(r['time_ms'] for r in rows):.0f} | {order} |")
    print()

    print("### Table 2 (cosine, alpha 0.95) and Table 3's layout (t-SNE, same count, seed 1)\n")
    print("| motion | file | frames | cosine keys | ratio | E | tsne keys | ratio | E |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    for name, rel in TABLE2:
        path = os.path.join(a.data, rel)
        j = run_json(kp, ["compare", path, "--json", "--methods", "cosine,tsne"])
        c, t = j["methods"]
        print(f"| {name} | {rel} | {j['frames']} | {c['key_count']} | {c['compression_ratio_pct']:.2f} % | "
              f"{c['paper_E']:.2f} | {t['key_count']} | {t['compression_ratio_pct']:.2f} % | {t['paper_E']:.2f} |")
    print()

    if a.svg_dir:
        jump = os.path.join(a.data, "cmu/02_04.bvh")
        count = run_json(kp, ["extract", jump, "--json"])["key_count"]
        print(f"### Jump key-pose strips ({count} keys)\n")
        for method in STRIPS:
            out = os.path.join(a.svg_dir, f"jump_{method}.svg")
            args = ["render", jump, "-o", out, "--method", method]
            if method != "cosine":
                args += ["--keys", str(count)]
            line = subprocess.run([kp] + args, check=True, capture_output=True, text=True).stdout.strip()
            print(f"- `keypose {' '.join(args)}`: {line}")
        print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
