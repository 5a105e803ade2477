#!/usr/bin/env python3
"""Reads and extracts every motion file under the folders given, as a user's script does: default
settings, nothing else. What bench/whole_process.sh times as a whole process against
`keypose batch --jobs 1` (and, on an empty folder, as the script's start-up).

  PYTHONPATH=build/release/python /usr/bin/python3 bench/read_extract_all.py ../shared/data/cmu [--passes 2]

--passes P goes over the files P times in the one process and prints, on stderr, the minor page
faults of each pass (getrusage): the first pass pays for the memory's first touch, the later ones
show what a file costs once the process has warmed up.
"""

import argparse
import resource
import sys

import keypose


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("inputs", nargs="+")
    ap.add_argument("--passes", type=int, default=1)
    args = ap.parse_args()
    paths = [p for p, _ in keypose.discover(args.inputs)]
    for i in range(args.passes):
        before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
        for p in paths:
            keypose.extract(keypose.read(p)).to_dict()
        if args.passes > 1:
            faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before
            print(f"pass {i + 1}: {faults} minor page faults, {faults / max(len(paths), 1):.1f} per file", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
