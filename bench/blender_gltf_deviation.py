#!/usr/bin/python3
"""How far Blender 3.4 plays keypose's glTF from what keypose measured, between keys.

For every motion of the shared data (manifest.tsv: BVH, and AMC with its ASF) and each glTF
interpolation (slerp: LINEAR samplers, cubic: CUBICSPLINE), extracts 10 % of the frames as keys
(keypose.extract(ratio=10), the CLI's detected unit), writes the .glb `keypose extract
--write-gltf` writes, and has Blender 3.4 import every file in one headless run
(tests/gltf/blender_check.py: the armature's bone heads at every analysed frame time, glTF axes,
metres). Prints, per file and interpolation, the largest distance of a joint from keypose's
rebuilt frame (forward kinematics of the reconstruction, turned like the glTF to +Y up) at the
keys and between them, then the range over the files. The figures in docs/formats.md ("glTF
output") and the warnings of gltf_client_warnings (src/render/gltf_export.cpp) come from it.

    PYTHONPATH=build/ci/python /usr/bin/python3 bench/blender_gltf_deviation.py \\
        --data ../shared/data --work /tmp/blender-gltf [--only cmu/02_01.bvh ...]
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import warnings

import numpy as np

import keypose

HERE = os.path.dirname(os.path.abspath(__file__))
BLENDER_CHECK = os.path.join(HERE, "..", "tests", "gltf", "blender_check.py")


def rotate(q, points):
    """points (N x 3) turned by the unit quaternion q = [x, y, z, w]."""
    x, y, z, w = q
    m = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    return points @ m.T


def motions(data):
    with open(os.path.join(data, "manifest.tsv"), newline="") as f:
        for row in csv.DictReader(f, delimiter="\t"):
            if row["file"].endswith((".bvh", ".amc")):
                yield row["file"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True)
    ap.add_argument("--work", required=True, help="scratch folder for the .glb files and Blender's answers")
    ap.add_argument("--only", nargs="*", help="these files of the data (relative paths) instead of all")
    ap.add_argument("--blender", default="blender")
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)
    cases, jobs = [], {"gltf": []}
    for rel in args.only or list(motions(args.data)):
        m = keypose.read(os.path.join(args.data, rel))
        for interp in ("slerp", "cubic"):
            ex = keypose.extract(m, ratio=10.0, interp=interp)
            glb = os.path.join(args.work, "%d.glb" % len(cases))
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # the warnings this script measures
                record = keypose.write_gltf(ex, glb)
            metres = ex.to_dict()["error"]["unit_cm"] / 100.0
            rebuilt = ex.reconstruction.positions()  # (F x J x 3), skeleton units
            expected = rotate(record["up_rotation"], rebuilt.reshape(-1, 3) * metres).reshape(rebuilt.shape)
            times = [float((r + ex.first_frame) * ex.analysed.frame_time) for r in range(ex.frames)]
            keyset = set(int(k) for k in ex.key_rows)
            cases.append((rel, interp, expected, keyset))
            jobs["gltf"].append({"file": glb, "times": times, "bones": m.joint_names})
    jobs_path = os.path.join(args.work, "jobs.json")
    out_path = os.path.join(args.work, "out.json")
    with open(jobs_path, "w") as f:
        json.dump(jobs, f)
    log = os.path.join(args.work, "blender.log")
    with open(log, "w") as f:
        rc = subprocess.call([args.blender, "-b", "--factory-startup", "--python", BLENDER_CHECK, "--",
                              jobs_path, out_path], stdout=f, stderr=subprocess.STDOUT)
    if rc != 0:
        sys.exit("blender failed (exit %d): see %s" % (rc, log))
    with open(out_path) as f:
        result = json.load(f)
    summary = {"slerp": [], "cubic": []}
    print("file\tinterp\tat_keys_mm\tbetween_keys_mm")
    for (rel, interp, expected, keyset), r in zip(cases, result["gltf"]):
        played = np.array(r["positions"])
        d = np.linalg.norm(played - expected, axis=2).max(axis=1) * 1000.0  # per frame, mm
        at_keys = max(d[f] for f in keyset)
        between = max((d[f] for f in range(len(d)) if f not in keyset), default=0.0)
        summary[interp].append((between, rel))
        print("%s\t%s\t%.4f\t%.3f" % (rel, interp, at_keys, between))
    for interp, rows in summary.items():
        rows.sort()
        print("%s: between keys %.3f mm (%s) .. %.3f mm (%s) over %d files" %
              (interp, rows[0][0], rows[0][1], rows[-1][0], rows[-1][1], len(rows)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
