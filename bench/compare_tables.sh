#!/bin/sh
# Prints the tables of docs/results.md, "Beyond the paper": `keypose compare` on the walk, run,
# jump and kick at the cosine method's key count (alpha 0.95), and E / mean position error versus
# the key count N for every method on the walk.
#   usage: bench/compare_tables.sh [KEYPOSE_BINARY] [DATA_DIR]
set -eu
KEYPOSE=${1:-build/keypose}
DATA=${2:-../shared/data}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

echo "### Every method at the paper's key count (cosine, alpha = 0.95), linear interpolation"
echo
# The Daz-friendly skeleton is in centimetres (hips about 85 units above the floor), the cgspeed
# MotionBuilder one in CMU units of 1/0.45 inch (the default of --unit-cm).
for f in cmu/02_01 cmu/02_03 cmu/02_04 cmu-variants/daz/10_01; do
  unit=""
  case $f in cmu-variants/daz/*) unit="--unit-cm 1" ;; esac
  # shellcheck disable=SC2086
  "$KEYPOSE" compare "$DATA/$f.bvh" --json $unit > "$TMP/c.json"
  python3 - "$TMP/c.json" "$f" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
print(f"**{sys.argv[2]}** ({j['frames']} analysed frames, {j['keys']} keys = {100*j['keys']/j['frames']:.2f} %)")
print()
print("| method | keys | ratio % | paper E | mean cm | max cm | worst joint (frame) | time ms |")
print("|---|---:|---:|---:|---:|---:|---|---:|")
for m in j["methods"]:
    print(f"| {m['method']} | {m['key_count']} | {m['compression_ratio_pct']:.2f} | {m['paper_E']:.1f} | "
          f"{m['position_mean_cm']:.2f} | {m['position_max_cm']:.2f} | {m['worst']['joint']} ({m['worst']['frame']}) | "
          f"{m['time_ms']:.0f} |")
print()
PY
done

echo "### E and mean position error (cm) versus key count, walk cmu/02_01"
echo
for n in 5 10 15 20 25 30 40; do
  "$KEYPOSE" compare "$DATA/cmu/02_01.bvh" --keys "$n" --json > "$TMP/n$n.json"
done
python3 - "$TMP" <<'PY'
import json, sys, os
ns = [5, 10, 15, 20, 25, 30, 40]
runs = {n: json.load(open(os.path.join(sys.argv[1], f"n{n}.json"))) for n in ns}
methods = [m["method"] for m in runs[ns[0]]["methods"]]
for label, field, fmt in [("paper E", "paper_E", "{:.1f}"), ("mean cm", "position_mean_cm", "{:.2f}")]:
    print(f"| {label} | " + " | ".join(f"N={n}" for n in ns) + " |")
    print("|" + "|".join(["---"] + ["---:"] * len(ns)) + "|")
    for meth in methods:
        vals = []
        for n in ns:
            m = next(x for x in runs[n]["methods"] if x["method"] == meth)
            v = fmt.format(m[field])
            if m["key_count"] != n:
                v += f" ({m['key_count']} keys)"
            vals.append(v)
        print(f"| {meth} | " + " | ".join(vals) + " |")
    print()
PY

echo "### Error budget: keys needed to keep every joint within CM (walk cmu/02_01, --max-error)"
echo
echo "| method | 1 cm | 2 cm | 5 cm |"
echo "|---|---:|---:|---:|"
for m in cosine uniform curve greedy optimal; do
  row="| $m |"
  for cm in 1 2 5; do
    cell=$("$KEYPOSE" extract "$DATA/cmu/02_01.bvh" --method "$m" --max-error "$cm" --json |
      python3 -c "import json,sys; j=json.load(sys.stdin); print(f\"{j['key_count']} ({j['error']['position_max_cm']:.2f})\")")
    row="$row $cell |"
  done
  echo "$row"
done
echo
