#!/usr/bin/env python3
"""The share of a function in another by CPU samples: of the samples of a `perf record
--call-graph dwarf` whose stack holds WITHIN, the percentage whose stack also holds FUNCTION
(inlined frames count), and the leaf functions of those. For stage shares such as contact
detection in an extract (docs/results.md):

  perf record -F 2000 --call-graph dwarf,16384 -o extract.perf \\
      build/ci/bench/contacts_bench --benchmark_filter='BM_Extract/0' --benchmark_min_time=1
  python3 bench/stack_share.py extract.perf detect_contacts_posed extract_keys
"""
import collections
import subprocess
import sys


def stacks(perf_data):
    text = subprocess.run(["perf", "script", "-i", perf_data, "-F", "ip,sym"], capture_output=True,
                          text=True, check=True).stdout
    stack = []
    for line in text.splitlines():
        if not line.strip():
            if stack:
                yield stack
            stack = []
            continue
        parts = line.split(None, 1)
        stack.append(parts[1] if len(parts) > 1 else parts[0])
    if stack:
        yield stack


def main():
    if len(sys.argv) != 4:
        sys.exit("usage: stack_share.py PERF_DATA FUNCTION WITHIN")
    perf_data, function, within = sys.argv[1:]
    inside = [s for s in stacks(perf_data) if any(within in f for f in s)]
    hits = [s for s in inside if any(function in f for f in s)]
    if not inside:
        sys.exit(f"stack_share.py: no sample holds {within}")
    print(f"{function}: {100.0 * len(hits) / len(inside):.1f} % of the {len(inside)} samples in {within}")
    for leaf, n in collections.Counter(s[0] for s in hits).most_common(8):
        print(f"  {100.0 * n / len(inside):5.1f} %  {leaf[:100]}")


if __name__ == "__main__":
    main()
