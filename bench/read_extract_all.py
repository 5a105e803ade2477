#!/usr/bin/env python3
"""Reads and extracts every motion file under the folders given, as a user's script does: default
settings, nothing else. What bench/whole_process.sh times as a whole process against
`keypose batch --jobs 1` (and, on an empty folder, as the script's start-up).

  PYTHONPATH=build/release/python /usr/bin/python3 bench/read_extract_all.py ../shared/data/cmu [--passes 2]

--passes P goes over the files P times in the one process and prints, on stderr, the minor page
faults of each pass (getrusage): the first pass pays for the memory's first touch, the later ones
show what a file costs once the process has warmed up.

The arguments are read from sys.argv, not with argparse: importing argparse costs about 10 ms
(`python3 -X importtime`, it brings re, enum, gettext, shutil), which is the script's choice and
not the package's, and was a tenth of the 25 files' time (docs/python.md, "Start-up").
"""

import sys

import keypose

USAGE = "usage: read_extract_all.py INPUT... [--passes P]"


def arguments(argv):
    """(inputs, passes) from the command line; exits 1 with the usage on a bad one."""
    inputs, passes = [], 1
    rest = iter(argv)
    for arg in rest:
        if arg in ("-h", "--help"):
            print(USAGE + "\n\n" + __doc__)
            sys.exit(0)
        if arg == "--passes" or arg.startswith("--passes="):
            value = arg.partition("=")[2] if "=" in arg else next(rest, "")
            if not value.isdigit() or int(value) < 1:
                sys.exit(f"{USAGE}\nread_extract_all.py: --passes needs a whole number >= 1, got {value!r}")
            passes = int(value)
        elif arg.startswith("-"):
            sys.exit(f"{USAGE}\nread_extract_all.py: unknown option {arg}")
        else:
            inputs.append(arg)
    if not inputs:
        sys.exit(f"{USAGE}\nread_extract_all.py: no input given")
    return inputs, passes


def main():
    inputs, passes = arguments(sys.argv[1:])
    paths = [p for p, _ in keypose.discover(inputs)]
    if passes > 1:
        import resource
    for i in range(passes):
        if passes > 1:
            before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
        for p in paths:
            keypose.extract(keypose.read(p)).to_dict()
        if passes > 1:
            faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before
            print(f"pass {i + 1}: {faults} minor page faults, {faults / max(len(paths), 1):.1f} per file", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
