#!/usr/bin/env python3
"""Reproduce the layout of Li et al.'s Table 2 (motion, total frames, key frames, compression
ratio, E) and Table 1 (cosine similarity of four poses of a jump) with the keypose CLI.

usage: bench/paper_tables.py [--keypose PATH] [--data DIR] [--alpha A]

PATH defaults to $KEYPOSE or build/keypose; DIR to $KEYPOSE_DATA_DIR or ../shared/data.
Only the Python standard library is used. Every number printed comes from `keypose extract
--json` and `keypose similarity --json`; the Table 1 frames are chosen from the BVH data by the
rule in choose_jump_frames() (documented in docs/results.md).
"""

import argparse
import json
import os
import subprocess
import sys

TABLE2 = [
    ("Walk", "cmu/02_01.bvh"),
    ("Run", "cmu/02_03.bvh"),
    ("Jump", "cmu/02_04.bvh"),
    ("Kick (Daz)", "cmu-variants/daz/10_01.bvh"),
    ("Jump (Daz)", "cmu-variants/daz/13_13.bvh"),
]
TABLE1_FILE = "cmu/02_04.bvh"


def run_json(keypose, args):
    out = subprocess.run([keypose] + args, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def read_channels(path):
    """Channel names per joint and the frame rows of a BVH file (enough for the rule below)."""
    joints, channels, rows = [], [], []
    with open(path, encoding="utf-8", newline=None) as f:
        lines = f.read().split("\n")
    i = 0
    while i < len(lines) and lines[i].strip() != "MOTION":
        words = lines[i].split()
        if words and words[0] in ("ROOT", "JOINT"):
            joints.append(words[1])
        elif words and words[0] == "CHANNELS":
            channels.extend((joints[-1], name) for name in words[2:])
        i += 1
    for line in lines[i + 3:]:
        if line.strip():
            rows.append([float(v) for v in line.split()])
    return channels, rows


def choose_jump_frames(path, first):
    """Standing, bending, squatting and airborne frames of a standing jump (file frame indices).

    airborne:  the analysed frame with the highest root (Hips Yposition);
    squatting: the lowest root before it (deepest crouch before take-off);
    standing:  the first analysed frame (the subject stands still before the jump);
    bending:   the first frame after standing whose mean knee flexion (LeftLeg, RightLeg
               Xrotation) is half-way between standing and squatting.
    """
    channels, rows = read_channels(path)
    height = channels.index(("Hips", "Yposition"))
    knees = [channels.index(("LeftLeg", "Xrotation")), channels.index(("RightLeg", "Xrotation"))]
    analysed = range(first, len(rows))
    airborne = max(analysed, key=lambda f: rows[f][height])
    squat = min(range(first, airborne), key=lambda f: rows[f][height])
    standing = first
    knee = lambda f: sum(rows[f][k] for k in knees) / len(knees)
    half = 0.5 * (knee(standing) + knee(squat))
    bending = next(f for f in range(standing, squat) if knee(f) >= half)
    return [standing, bending, squat, airborne], {
        f: (rows[f][height], knee(f)) for f in (standing, bending, squat, airborne)
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--keypose", default=os.environ.get("KEYPOSE", "build/keypose"))
    ap.add_argument("--data", default=os.environ.get("KEYPOSE_DATA_DIR", "../shared/data"))
    ap.add_argument("--alpha", default="0.95")
    a = ap.parse_args()

    print(f"Table 2 (alpha = {a.alpha}, T-pose frame skipped, linear interpolation, E over all channels)")
    print(f"{'motion':<12} {'file':<28} {'frames':>6} {'keys':>5} {'ratio %':>8} {'E':>10} {'E(feat)':>10}")
    for name, rel in TABLE2:
        j = run_json(a.keypose, ["extract", os.path.join(a.data, rel), "--alpha", a.alpha, "--json"])
        print(f"{name:<12} {rel:<28} {j['frames']:>6} {j['key_count']:>5} {j['compression_ratio_pct']:>8.2f} "
              f"{j['error']['paper_E']:>10.2f} {j['error']['feature_E']:>10.2f}")

    path = os.path.join(a.data, TABLE1_FILE)
    first = run_json(a.keypose, ["extract", path, "--json"])["first_frame"]
    frames, info = choose_jump_frames(path, first)
    labels = ["standing", "bending", "squatting", "airborne"]
    print()
    print(f"Table 1 (cosine similarity of the feature vectors, {TABLE1_FILE})")
    for label, f in zip(labels, frames):
        h, k = info[f]
        print(f"  {label:<10} frame {f:>4}: root height {h:6.2f}, mean knee flexion {k:6.1f} deg")
    s = run_json(a.keypose, ["similarity", path, "--frames", ",".join(map(str, frames)), "--json"])
    print(f"{'':<20}" + "".join(f"{l:>11}" for l in labels))
    for label, f, row in zip(labels, frames, s["matrix"]):
        print(f"{label + ' (' + str(f) + ')':<20}" + "".join(f"{v:>11.4f}" for v in row))
    return 0


if __name__ == "__main__":
    sys.exit(main())
